// Augmentations: identity cases, fill, reproducibility, gradients, and the
// warp against ATen's grid_sample composite.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include "r3m/core/errors.h"
#include "r3m/guidance/augment.h"
#include "warp_reference.h"

namespace r3m {
namespace {

TEST(Augment, IdentityHomographyKeepsTheImage) {
  const at::Tensor images = at::rand({2, 3, 16, 20});
  const at::Tensor warped = warp_homography(images, at::eye(3, at::kDouble).expand({2, 3, 3}), 1.0);
  EXPECT_TRUE(at::allclose(warped, images, 1e-5, 1e-5));
}

// The warp's own bilinear pass against the composite it replaced: the grid
// from a matmul, grid_sample, and the inside weight by grid-sampling an
// all-ones image; values and the gradient to the images. A perspective
// homography with a fractional shift puts taps on both sides of every border.
struct WarpCase {
  static constexpr int64_t h = 24, w = 32;
  at::Tensor images, homographies, grid;
  WarpCase() {
    at::manual_seed(3);
    images = at::rand({2, 3, h, w});
    homographies = at::stack({at::tensor({1.1, 0.05, -2.3, -0.04, 0.95, 3.7, 1e-3, -2e-3, 1.0}, at::kDouble),
                              at::tensor({0.8, 0.0, 5.5, 0.1, 1.2, -4.25, 0.0, 4e-3, 1.0}, at::kDouble)})
                       .view({2, 3, 3});
    grid = testing::homography_grid(homographies, h, w);
  }
  at::Tensor composite(const at::Tensor& input, double fill) const {
    return testing::grid_sample_warp(input, grid, fill);
  }
};

TEST(Augment, WarpEqualsGridSamplingWithAnAllOnesMask) {
  const WarpCase c;
  const at::Tensor warped = warp_homography(c.images, c.homographies, 0.7);
  EXPECT_LT((warped - c.composite(c.images, 0.7)).abs().max().item<double>(), 1e-5);
  const at::Tensor inside = at::grid_sampler(at::ones({2, 1, c.h, c.w}), c.grid, 0, 0, false);
  EXPECT_GT((inside < 1).sum().item<int64_t>(), 100) << "the homographies must reach outside the image";
  EXPECT_THROW(warp_homography(c.images, c.homographies[0], 0.7), InputError);
}

TEST(Augment, WarpGradientEqualsGridSamplers) {
  const WarpCase c;
  const at::Tensor upstream = at::randn({2, 3, c.h, c.w});
  const at::Tensor ours = c.images.clone().requires_grad_();
  const at::Tensor theirs = c.images.clone().requires_grad_();
  warp_homography(ours, c.homographies, 0.7).backward(upstream);
  c.composite(theirs, 0.7).backward(upstream);
  EXPECT_GT(theirs.grad().abs().sum().item<double>(), 1.0);
  EXPECT_LT((ours.grad() - theirs.grad()).abs().max().item<double>(), 1e-5);
}

// Taps far outside the image, and a homography that sends pixels to
// infinity (w = 0 on a line through the image), give the fill and no
// gradient, never a read out of range.
TEST(Augment, WarpFarOutsideAndAtInfinityIsFill) {
  const at::Tensor images = at::rand({1, 3, 8, 8}).requires_grad_();
  const at::Tensor far = at::tensor({1.0, 0.0, 1e9, 0.0, 1.0, -1e9, 0.0, 0.0, 1.0}, at::kDouble).view({1, 3, 3});
  const at::Tensor warped = warp_homography(images, far, 0.25);
  EXPECT_TRUE(at::allclose(warped, at::full_like(warped, 0.25)));
  warped.sum().backward();
  EXPECT_EQ(images.grad().abs().sum().item<double>(), 0.0);
  const at::Tensor horizon = at::tensor({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, -4.0}, at::kDouble).view({1, 3, 3});
  EXPECT_FALSE(warp_homography(images, horizon, 0.25).isnan().any().item<bool>());
}

// The taps are 32-bit offsets: a larger plane is one InputError, checked
// before any pixel is touched (the expanded image allocates nothing).
TEST(Augment, WarpRefusesPlanesBeyond32BitOffsets) {
  const at::Tensor huge = at::zeros({1, 3, 1, 1}).expand({1, 3, 65536, 32769});
  const at::Tensor identity = at::eye(3, at::kDouble).view({1, 3, 3});
  try {
    warp_homography(huge, identity, 1.0);
    FAIL() << "a 2^31-pixel plane was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2^31"), std::string::npos) << e.what();
  }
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
