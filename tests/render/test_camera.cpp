#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <cmath>

#include "r3m/core/errors.h"
#include "r3m/render/camera.h"
#include "r3m/render/views.h"
#include "render_test_util.h"

namespace r3m {
namespace {

constexpr double kPi = 3.14159265358979323846;

void expect_matrix(const at::Tensor& m, const std::array<std::array<double, 4>, 4>& want, double tol) {
  const at::Tensor d = m.to(at::kDouble);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(d[r][c].item<double>(), want[r][c], tol) << "entry " << r << "," << c;
}

TEST(Camera, PerspectiveMatrixMatchesHandComputedValues) {
  const at::Tensor p = perspective_matrix({60.0, 1.0, 0.1, 10.0});
  const double f = 1.0 / std::tan(kPi / 6);  // 1.7320508
  expect_matrix(p, {{{f, 0, 0, 0}, {0, f, 0, 0}, {0, 0, -10.1 / 9.9, -2.0 / 9.9}, {0, 0, -1, 0}}}, 1e-12);
  const at::Tensor wide = perspective_matrix({90.0, 2.0, 1.0, 3.0});
  expect_matrix(wide, {{{0.5, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, -2, -3}, {0, 0, -1, 0}}}, 1e-12);
}

TEST(Camera, OrbitViewMatricesMatchHandComputedValues) {
  const Cameras c = test::cams_deg({{2.0, 0.0, 0.0}, {1.0, 30.0, 90.0}});
  // r=2, e=0, a=0: eye (2,0,0); camera z = +x, x = up^z = (0,0,-1), y = +y.
  expect_matrix(c.view[0], {{{0, 0, -1, 0}, {0, 1, 0, 0}, {1, 0, 0, -2}, {0, 0, 0, 1}}}, 1e-6);
  // r=1, e=30, a=90: eye (0, 1/2, sqrt3/2); x = (1,0,0), y = (0, sqrt3/2, -1/2).
  const double s = std::sqrt(3.0) / 2;
  expect_matrix(c.view[1], {{{1, 0, 0, 0}, {0, s, -0.5, 0}, {0, 0.5, s, -1}, {0, 0, 0, 1}}}, 1e-6);
  EXPECT_NEAR(c.eye[1][1].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(c.eye[1][2].item<double>(), s, 1e-6);
}

TEST(Camera, OriginProjectsToImageCenterAndEyeToCameraOrigin) {
  const Cameras c = test::cams_deg({{1.5, 20.0, 45.0}, {1.2, -60.0, 200.0}, {3.0, 90.0, 10.0}});
  const at::Tensor clip = to_clip_space(at::zeros({1, 3}, at::kFloat), c.mvp());
  for (int64_t b = 0; b < 3; ++b) {
    EXPECT_NEAR(clip[b][0][0].item<float>(), 0.f, 1e-5);
    EXPECT_NEAR(clip[b][0][1].item<float>(), 0.f, 1e-5);
    EXPECT_NEAR(clip[b][0][3].item<float>(), c.eye[b].norm().item<float>(), 1e-5);  // w = distance
    const at::Tensor rot = c.view[b].slice(0, 0, 3).slice(1, 0, 3);
    EXPECT_TRUE(at::allclose(at::matmul(rot, rot.t()), at::eye(3), 1e-5, 1e-5)) << "view " << b;
    EXPECT_NEAR(at::det(rot.to(at::kDouble)).item<double>(), 1.0, 1e-5);
    const at::Tensor eye_cam = at::matmul(c.view[b], at::cat({c.eye[b], at::ones({1})}));
    EXPECT_LT(eye_cam.slice(0, 0, 3).abs().max().item<float>(), 1e-5);
  }
}

TEST(Camera, InvalidParametersThrowConfigError) {
  EXPECT_THROW(perspective_matrix({0.0, 1.0, 0.1, 10.0}), ConfigError);
  EXPECT_THROW(perspective_matrix({60.0, 1.0, 1.0, 0.5}), ConfigError);
  EXPECT_THROW(orbit_cameras(at::zeros({2}), at::zeros({2}), at::zeros({2})), ConfigError);
  EXPECT_THROW(orbit_cameras(at::ones({2}), at::zeros({3}), at::zeros({2})), ConfigError);
}

TEST(Views, FrontViewSamplerIsSeededWithViewZeroAtTheCenter) {
  FrontViewOptions o;
  o.n_views = 6;
  o.center_azim = 0.3;
  o.center_elev = -0.2;
  const ViewSet a = sample_front_views(o, 7), b = sample_front_views(o, 7), c = sample_front_views(o, 8);
  EXPECT_TRUE(at::equal(a.azim, b.azim));
  EXPECT_TRUE(at::equal(a.elev, b.elev));
  EXPECT_FALSE(at::equal(a.azim, c.azim));
  EXPECT_FLOAT_EQ(a.azim[0].item<float>(), 0.3f);
  EXPECT_FLOAT_EQ(a.elev[0].item<float>(), -0.2f);
  EXPECT_TRUE(at::all(a.radius == 1.5f).item<bool>());
}

TEST(Views, FrontViewSpreadFollowsStd) {
  FrontViewOptions o;
  o.n_views = 4001;
  o.std = 4.0;
  const ViewSet v = sample_front_views(o, 1);
  const double se = v.elev.slice(0, 1).to(at::kDouble).std().item<double>();
  const double sa = v.azim.slice(0, 1).to(at::kDouble).std().item<double>();
  EXPECT_NEAR(se, kPi / 4, 0.05 * kPi / 4);
  EXPECT_NEAR(sa, 2 * kPi / 4, 0.05 * 2 * kPi / 4);
  EXPECT_NEAR(v.elev.slice(0, 1).to(at::kDouble).mean().item<double>(), 0.0, 0.05);
}

TEST(Views, PaperSetsHaveTheirRadiiAndColors) {
  FrontViewOptions o;
  o.n_views = 200;
  const ViewSet full = sample_view_set(RenderSetKind::Full, o, 3);
  const ViewSet local = sample_view_set(RenderSetKind::Local, o, 3);
  const ViewSet displ = sample_view_set(RenderSetKind::Displ, o, 3);
  EXPECT_TRUE(at::all(full.radius == 1.5f).item<bool>());
  EXPECT_GE(local.radius.min().item<float>(), 1.0f);
  EXPECT_LE(local.radius.max().item<float>(), 1.5f);
  EXPECT_GT(local.radius.std().item<float>(), 0.1f);  // U(1,1.5) has std 0.144
  EXPECT_TRUE(at::equal(local.radius, displ.radius));
  EXPECT_TRUE(at::equal(full.azim, local.azim));
  EXPECT_FALSE(full.grey);
  EXPECT_FALSE(local.grey);
  EXPECT_TRUE(displ.grey);
  EXPECT_THROW(sample_front_views(FrontViewOptions{0}, 1), ConfigError);
  // The names log.jsonl and the plots use, in the loss weights' order.
  EXPECT_STREQ(render_set_name(kRenderSetKinds[0]), "full");
  EXPECT_STREQ(render_set_name(kRenderSetKinds[1]), "local");
  EXPECT_STREQ(render_set_name(kRenderSetKinds[2]), "displ");
}

// to_clip_space is one kernel (forward and backward) instead of a broadcast
// matmul; both must agree with the matmul formula, values and gradients,
// and camera matrices that need a gradient take the matmul path.
TEST(Camera, ClipSpaceKernelEqualsTheHomogeneousMatmul) {
  at::manual_seed(5);
  const Cameras cams = orbit_cameras(at::full({3}, 2.5, at::kDouble), at::tensor({-0.5, 0.0, 0.7}, at::kDouble),
                                     at::tensor({0.0, 2.1, 4.4}, at::kDouble));
  const at::Tensor mvp = cams.mvp().to(at::kDouble);
  const at::Tensor points = at::randn({257, 3}, at::kDouble).requires_grad_(true);
  const at::Tensor weights = at::randn({3, 257, 4}, at::kDouble);
  const at::Tensor clip = to_clip_space(points, mvp);
  (clip * weights).sum().backward();
  const at::Tensor grad = points.grad().clone();
  points.grad().zero_();
  const at::Tensor hom = at::cat({points, at::ones({257, 1}, at::kDouble)}, 1);
  const at::Tensor expected = at::matmul(hom.unsqueeze(0), mvp.transpose(1, 2));
  (expected * weights).sum().backward();
  EXPECT_LT((clip - expected).abs().max().item<double>(), 1e-12);
  EXPECT_LT((grad - points.grad()).abs().max().item<double>(), 1e-12);
  const at::Tensor learnable = mvp.clone().requires_grad_(true);
  (to_clip_space(points.detach(), learnable) * weights).sum().backward();
  const at::Tensor camera_grad = learnable.grad();
  EXPECT_GT(camera_grad.abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace r3m
