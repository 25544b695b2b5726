// Augmentations: identity cases, fill, reproducibility, gradients.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include "r3m/core/errors.h"
#include "r3m/guidance/augment.h"

namespace r3m {
namespace {

TEST(Augment, IdentityHomographyKeepsTheImage) {
  const at::Tensor images = at::rand({2, 3, 16, 20});
  const at::Tensor warped = warp_homography(images, at::eye(3, at::kDouble).expand({2, 3, 3}), 1.0);
  EXPECT_TRUE(at::allclose(warped, images, 1e-5, 1e-5));
}

// The warp computes its grid and its inside weight in one loop; this is the
// composite it replaced: the grid from a matmul, the weight by grid-sampling
// an all-ones image. A perspective homography with a fractional shift puts
// taps on both sides of every border.
TEST(Augment, WarpEqualsGridSamplingWithAnAllOnesMask) {
  const int64_t h = 24, w = 32;
  at::manual_seed(3);
  const at::Tensor images = at::rand({2, 3, h, w});
  const at::Tensor hs = at::stack({at::tensor({1.1, 0.05, -2.3, -0.04, 0.95, 3.7, 1e-3, -2e-3, 1.0}, at::kDouble),
                                   at::tensor({0.8, 0.0, 5.5, 0.1, 1.2, -4.25, 0.0, 4e-3, 1.0}, at::kDouble)})
                            .view({2, 3, 3});
  const at::Tensor ys = at::arange(h, at::kDouble).view({h, 1}).expand({h, w});
  const at::Tensor xs = at::arange(w, at::kDouble).view({1, w}).expand({h, w});
  const at::Tensor mapped = at::matmul(at::stack({xs, ys, at::ones_like(xs)}, -1).view({1, -1, 3}), hs.transpose(1, 2));
  const at::Tensor x = mapped.select(2, 0) / mapped.select(2, 2), y = mapped.select(2, 1) / mapped.select(2, 2);
  const at::Tensor grid = at::stack({(2 * x + 1) / w - 1, (2 * y + 1) / h - 1}, -1).view({2, h, w, 2}).to(at::kFloat);
  const at::Tensor inside = at::grid_sampler(at::ones({2, 1, h, w}), grid, 0, 0, false);
  const at::Tensor expected = at::grid_sampler(images, grid, 0, 0, false) + (1 - inside) * 0.7;
  const at::Tensor warped = warp_homography(images, hs, 0.7);
  EXPECT_LT((warped - expected).abs().max().item<double>(), 1e-5);
  EXPECT_GT((inside < 1).sum().item<int64_t>(), 100) << "the homographies must reach outside the image";
  EXPECT_THROW(warp_homography(images, hs[0], 0.7), InputError);
}

TEST(Augment, ShiftFillsFromOutside) {
  const at::Tensor images = at::zeros({1, 3, 8, 8});
  // Output pixel x reads input x + 4: the right half comes from outside.
  const at::Tensor shift = at::tensor({1.0, 0.0, 4.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0}, at::kDouble).view({1, 3, 3});
  const at::Tensor warped = warp_homography(images, shift, 1.0);
  EXPECT_NEAR(warped.index({0, 0, 3, 1}).item<float>(), 0.f, 1e-6);
  EXPECT_NEAR(warped.index({0, 0, 3, 7}).item<float>(), 1.f, 1e-6);
}

TEST(Augment, PerspectiveIsSeededAndProbabilityZeroIsIdentity) {
  const at::Tensor images = at::rand({4, 3, 32, 32});
  std::mt19937_64 a(7), b(7), c(8);
  const at::Tensor wa = random_perspective(images, {}, a);
  EXPECT_TRUE(at::equal(wa, random_perspective(images, {}, b)));
  EXPECT_FALSE(at::equal(wa, random_perspective(images, {}, c)));
  PerspectiveAugmentOptions never;
  never.probability = 0;
  EXPECT_TRUE(at::allclose(random_perspective(images, never, a), images, 1e-5, 1e-5));
}

TEST(Augment, CropMagnifiesAndPassesGradients) {
  // A horizontal ramp: a 10 % crop spans about a third of the range.
  const at::Tensor ramp = at::linspace(0, 1, 64).view({1, 1, 1, 64}).expand({1, 3, 64, 64}).contiguous();
  const at::Tensor input = ramp.clone().requires_grad_();
  std::mt19937_64 rng(3);
  const at::Tensor crop = random_resized_crop(input, {}, rng);
  const double span = (crop.max() - crop.min()).item<double>();
  EXPECT_GT(span, 0.2);
  EXPECT_LT(span, 0.45);
  crop.sum().backward();
  EXPECT_GT(input.grad().abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace r3m
