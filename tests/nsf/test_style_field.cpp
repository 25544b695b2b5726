// Neural style field and displacement schedule.
#include <gtest/gtest.h>

#include <torch/torch.h>

#include "r3m/core/errors.h"
#include "r3m/nsf/displacement.h"
#include "r3m/nsf/style_field.h"

namespace r3m {
namespace {

NsfOptions small_options() {
  NsfOptions o;
  o.fourier_features = 32;
  o.width = 64;
  return o;
}

at::Tensor unit_box_points(int64_t n) { return at::rand({n, 3}) - 0.5; }

TEST(StyleField, IterationZeroRendersTheInput) {
  const NeuralStyleField nsf(small_options());
  const StyleSample s = nsf.forward(unit_box_points(100), 0, 1500);
  EXPECT_TRUE(at::equal(s.colors, at::full({100, 3}, 0.5f)));
  EXPECT_TRUE(at::equal(s.displacements, at::zeros({100, 3})));
}

TEST(StyleField, LearnsFromZeroInitialisedHeads) {
  const NeuralStyleField nsf(small_options());
  torch::optim::Adam adam(nsf.parameters(), torch::optim::AdamOptions(1e-3));
  const at::Tensor points = unit_box_points(64);
  const at::Tensor target_color = at::tensor({0.9f, 0.1f, 0.1f});
  const at::Tensor target_shift = at::tensor({0.f, 0.05f, 0.f});
  auto loss_at = [&](int64_t it) {
    const StyleSample s = nsf.forward(points, it, 100);
    return (s.colors - target_color).pow(2).mean() + (s.displacements - target_shift).pow(2).mean();
  };
  const double first = loss_at(100).item<double>();
  for (int step = 0; step < 30; ++step) {
    adam.zero_grad();
    loss_at(100).backward();
    adam.step();
  }
  EXPECT_LT(loss_at(100).item<double>(), 0.5 * first);
}

TEST(StyleField, Bf16ForwardMatchesFp32AndKeepsFp32Gradients) {
  NsfOptions o;  // default sizes: 515 -> 256, 4 + 2 x 2 hidden layers
  const NeuralStyleField fp32(o);
  o.precision = Precision::BFloat16;
  const NeuralStyleField bf16(o);  // same seed, same fp32 master weights
  torch::NoGradGuard no_grad;
  for (auto& p : fp32.parameters()) p.normal_(0.0, 0.05);  // non-zero heads, so outputs differ from 0.5 / 0
  for (size_t i = 0; i < fp32.parameters().size(); ++i) bf16.parameters()[i].copy_(fp32.parameters()[i]);
  const at::Tensor points = unit_box_points(500);
  const StyleSample a = fp32.forward(points, 1500, 1500), b = bf16.forward(points, 1500, 1500);
  EXPECT_EQ(b.colors.scalar_type(), at::kFloat);
  EXPECT_EQ(b.displacements.scalar_type(), at::kFloat);
  const double color_error = (a.colors - b.colors).abs().max().item<double>();
  const double displacement_error =
      ((a.displacements - b.displacements).norm() / a.displacements.norm()).item<double>();
  EXPECT_LT(color_error, 0.02);
  EXPECT_LT(displacement_error, 0.05);
  EXPECT_GT(color_error, 0.0) << "bf16 really ran";
  {
    torch::AutoGradMode grad(true);
    const StyleSample s = bf16.forward(points, 1500, 1500);
    (s.colors.sum() + s.displacements.sum()).backward();
  }
  for (const auto& p : bf16.parameters()) {
    ASSERT_TRUE(p.grad().defined());
    EXPECT_EQ(p.grad().scalar_type(), at::kFloat);
  }
}

// Nonzero heads, so the field is not trivially symmetric at iteration 0.
void randomize(const NeuralStyleField& nsf) {
  torch::NoGradGuard no_grad;
  for (at::Tensor p : nsf.parameters()) p.uniform_(-0.3, 0.3);
}

TEST(StyleField, SymmetryMirrorsEveryAxisExactlyAndOnlyWhenAsked) {
  const at::Tensor points = unit_box_points(200);
  for (const Symmetry symmetry : {Symmetry::kNone, Symmetry::kX, Symmetry::kY, Symmetry::kZ}) {
    NsfOptions o = small_options();
    o.symmetry = symmetry;
    const NeuralStyleField nsf(o);
    randomize(nsf);
    const int64_t axis = symmetry == Symmetry::kNone ? 0 : static_cast<int64_t>(symmetry) - 1;
    at::Tensor mirror = at::ones({3});
    mirror[axis] = -1.0;
    const StyleSample at_x = nsf.forward(points, 100, 100), at_mirror = nsf.forward(points * mirror, 100, 100);
    const double color_gap = (at_x.colors - at_mirror.colors).abs().max().item<double>();
    const double shift_gap = (at_x.displacements * mirror - at_mirror.displacements).abs().max().item<double>();
    if (symmetry == Symmetry::kNone) {
      EXPECT_GT(color_gap, 1e-3);
      EXPECT_GT(shift_gap, 1e-3);
    } else {
      EXPECT_LT(color_gap, 1e-6) << "axis " << axis;
      EXPECT_LT(shift_gap, 1e-6) << "axis " << axis;
      // On the plane the displacement has no component across it.
      at::Tensor on_plane = points.clone();
      on_plane.select(1, axis).zero_();
      EXPECT_LT(nsf.forward(on_plane, 100, 100).displacements.select(1, axis).abs().max().item<double>(), 1e-6);
    }
  }
}

// The session keeps encode()'s output once it is settled and calls decode()
// alone: that must be forward(), bit for bit, with and without symmetry.
TEST(StyleField, EncodingSettlesOnceEveryFrequencyIsOnAndDecodeIsForward) {
  const at::Tensor points = unit_box_points(50);
  for (const Symmetry symmetry : {Symmetry::kNone, Symmetry::kY}) {
    NsfOptions o;  // 256 frequencies: over 1500 iterations all are on from 2 * 256^2 / 1500 = 87.4
    o.symmetry = symmetry;
    const NeuralStyleField nsf(o);
    randomize(nsf);
    EXPECT_FALSE(nsf.encoding_settled(87, 1500));
    EXPECT_TRUE(nsf.encoding_settled(88, 1500));
    EXPECT_FALSE(nsf.encoding_settled(88, 1000)) << "a shorter run switches its last frequencies on later";
    const at::Tensor settled = nsf.encode(points, 88, 1500);
    EXPECT_EQ(settled.size(0), symmetry == Symmetry::kNone ? 50 : 100);
    EXPECT_TRUE(at::equal(settled, nsf.encode(points, 1400, 1500)));
    EXPECT_FALSE(at::equal(nsf.encode(points, 87, 1500), settled));
    const StyleSample a = nsf.forward(points, 300, 1500), b = nsf.decode(settled);
    EXPECT_TRUE(at::equal(a.colors, b.colors));
    EXPECT_TRUE(at::equal(a.displacements, b.displacements));
  }
  {
    NsfOptions o = small_options();
    o.progressive_encoding = false;
    EXPECT_TRUE(NeuralStyleField(o).encoding_settled(0, 1500));
  }
  EXPECT_THROW(NeuralStyleField(small_options()).decode(at::zeros({4, 515})), InputError) << "wrong width";
}

TEST(StyleField, SameSeedSameField) {
  NsfOptions o = small_options();
  const at::Tensor points = unit_box_points(10);
  auto first_layer = [](const NeuralStyleField& f) { return f.named_state().at(1).second; };
  const NeuralStyleField a(o), b(o);
  o.seed = 1;
  const NeuralStyleField c(o);
  EXPECT_TRUE(at::equal(a.named_state().front().second, b.named_state().front().second));
  EXPECT_TRUE(at::equal(first_layer(a), first_layer(b)));
  EXPECT_FALSE(at::equal(first_layer(a), first_layer(c)));
  EXPECT_EQ(a.named_state().front().first, "fourier_matrix");
}

TEST(StyleField, ParameterCountMatchesText2MeshArchitecture) {
  const NeuralStyleField nsf;  // defaults: 515 -> 256, 4 x 256, heads 2 x 256 + 3
  int64_t count = 0;
  for (const auto& p : nsf.parameters()) count += p.numel();
  const int64_t base = 515 * 256 + 256 + 4 * (256 * 256 + 256);
  const int64_t head = 2 * (256 * 256 + 256) + 256 * 3 + 3;
  EXPECT_EQ(count, base + 2 * head);
}

TEST(StyleField, BadOptionsNameTheField) {
  NsfOptions o;
  o.sigma = 0;
  try {
    NeuralStyleField nsf(o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nsf.sigma"), std::string::npos);
  }
  const NeuralStyleField nsf(small_options());
  EXPECT_THROW(nsf.forward(at::zeros({4, 2}), 0, 10), InputError);
}

TEST(ProgressiveEncoding, FrequenciesSwitchOnInOrder) {
  const int64_t features = 16, total = 64;  // tau = 0.5
  EXPECT_TRUE(at::equal(progressive_weights(features, 0, total), at::zeros({features})));
  const at::Tensor mid = progressive_weights(features, 4, total);
  EXPECT_FLOAT_EQ(mid[0].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(mid[7].item<float>(), 1.f);
  EXPECT_FLOAT_EQ(mid[8].item<float>(), 0.f);
  EXPECT_TRUE(at::equal(progressive_weights(features, 9, total), at::ones({features})));
  EXPECT_THROW(progressive_weights(features, 0, 0), ConfigError);
}

TEST(BoundNorm, BoundedSmoothAndAliveAtZero) {
  const at::Tensor big = at::randn({50, 3}) * 10;
  EXPECT_LE(bound_norm(big, 0.1).norm(2, 1).max().item<double>(), 0.1 + 1e-7);
  const at::Tensor small = at::randn({50, 3}) * 1e-4;
  EXPECT_TRUE(at::allclose(bound_norm(small, 0.1), small, 1e-5, 1e-9));
  const at::Tensor zero = at::zeros({5, 3}).requires_grad_();
  const at::Tensor w = at::randn({5, 3});
  (bound_norm(zero, 0.1) * w).sum().backward();
  EXPECT_TRUE(at::allclose(zero.grad(), w, 1e-5, 1e-6)) << "identity Jacobian at d = 0";
}

TEST(DisplacementSchedule, LambdaOfEquation3) {
  EXPECT_DOUBLE_EQ(normal_weight(1, 0.4), 1.0);
  EXPECT_NEAR(normal_weight(1001, 0.4), std::pow(0.6, 10), 1e-12);
  EXPECT_NEAR(normal_weight(1001, 0.4), 0.006, 1e-3);
  EXPECT_THROW(normal_weight(0, 0.4), ConfigError);
  EXPECT_THROW(normal_weight(5, 1.0), ConfigError);
}

TEST(DisplacementSchedule, BlendOfEquation2) {
  const at::Tensor n = at::tensor({0.f, 0.f, 1.f}).repeat({2, 1});
  const at::Tensor d = at::tensor({0.3f, -0.2f, 0.5f, 1.f, 1.f, -1.f}).view({2, 3});
  EXPECT_TRUE(at::allclose(blend_displacement(d, n, 1.0), d * at::tensor({0.f, 0.f, 1.f})));
  EXPECT_TRUE(at::allclose(blend_displacement(d, n, 0.0), d));
  EXPECT_TRUE(at::allclose(blend_displacement(d, n, 0.25), 0.25 * d * at::tensor({0.f, 0.f, 1.f}) + 0.75 * d));
}

}  // namespace
}  // namespace r3m
