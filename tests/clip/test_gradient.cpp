// The image encoder's gradient with respect to its input matches central
// finite differences along random directions (fp32 model: loose tolerance).
#include <gtest/gtest.h>

#include "clip_test_util.h"
#include "r3m/clip/preprocess.h"

namespace r3m::clip {
namespace {

const ClipModel& tiny_model() {
  static const ClipModel m = ClipModel::from_state_dict(read_torch_save(test::tiny_weights()));
  return m;
}

// Scalar objective: projection of the embedding of prepared renders on `w`.
double objective(const at::Tensor& renders, const at::Tensor& w) {
  return (tiny_model().encode_image(prepare_renders(renders, 64)) * w).sum().item<double>();
}

void check_directional_derivatives(int64_t side) {
  at::manual_seed(7);
  const at::Tensor renders = at::rand({2, 3, side, side});
  const at::Tensor w = at::randn({2, 96});
  const at::Tensor x = renders.clone().requires_grad_(true);
  (tiny_model().encode_image(prepare_renders(x, 64)) * w).sum().backward();
  const at::Tensor grad = x.grad();
  ASSERT_TRUE(grad.defined());
  for (int trial = 0; trial < 3; ++trial) {
    const at::Tensor v = at::randn_like(renders);
    const double h = 1e-2;
    const double fd = (objective(renders + h * v, w) - objective(renders - h * v, w)) / (2 * h);
    const double analytic = (grad * v).sum().item<double>();
    EXPECT_NEAR(analytic, fd, 2e-2 * std::max(1.0, std::fabs(fd))) << "side " << side << " trial " << trial;
  }
}

TEST(ClipGradient, InputGradientMatchesFiniteDifferencesAtModelResolution) { check_directional_derivatives(64); }

TEST(ClipGradient, InputGradientFlowsThroughResize) { check_directional_derivatives(48); }

}  // namespace
}  // namespace r3m::clip
