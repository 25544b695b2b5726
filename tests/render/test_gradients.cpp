// Finite differences in double precision against the analytic gradients of
// every op. Hard visibility is discontinuous: the explicit escape is to score
// only interior pixels (all 8 neighbours on the same face), and each check
// asserts that no scored pixel changed its face under the perturbation.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <functional>

#include "r3m/render/antialias.h"
#include "r3m/render/interpolate.h"
#include "r3m/render/rasterize.h"
#include "r3m/render/renderer.h"
#include "r3m/render/shading.h"
#include "render_test_util.h"

namespace r3m {
namespace {

using LossFn = std::function<double(const at::Tensor&)>;

struct Tolerance {
  double step;  // central-difference step
  double atol;  // absolute tolerance
  double rtol;  // relative tolerance (of the analytic value)
};

// Compares every entry of `analytic` with central differences of `loss` at `x`.
void expect_matches_fd(const LossFn& loss, const at::Tensor& x, const at::Tensor& analytic, Tolerance tol) {
  const at::Tensor flat = x.detach().clone().reshape({-1});
  const at::Tensor an = analytic.reshape({-1});
  int64_t nonzero = 0;
  for (int64_t i = 0; i < flat.numel(); ++i) {
    at::Tensor plus = flat.clone(), minus = flat.clone();
    plus[i] += tol.step;
    minus[i] -= tol.step;
    const double fd = (loss(plus.view(x.sizes())) - loss(minus.view(x.sizes()))) / (2 * tol.step);
    const double a = an[i].item<double>();
    ASSERT_NEAR(fd, a, tol.atol + tol.rtol * std::abs(a)) << "entry " << i;
    nonzero += std::abs(a) > 1e-6;
  }
  EXPECT_GT(nonzero, an.numel() / 20) << "too few non-zero gradient entries to be a meaningful check";
}

// Pixels whose 3x3 neighbourhood lies on one face: [B,H,W] bool.
at::Tensor interior_mask(const at::Tensor& face_id) {
  const at::Tensor f = face_id.unsqueeze(1).to(at::kDouble);
  const at::Tensor hi = at::max_pool2d(f, 3, 1, 1), lo = -at::max_pool2d(-f, 3, 1, 1);
  return ((hi == lo) & (f >= 0)).squeeze(1);
}

struct Scene {
  at::Tensor vertices, faces, colors, clip;
  Cameras cams;
};

Scene sphere_scene(int level, int64_t seed) {
  at::manual_seed(static_cast<uint64_t>(seed));
  const MeshTensors s = test::icosphere_tensors(level);
  Scene sc;
  sc.vertices = (s.vertices.to(at::kDouble) + 0.02 * at::randn({s.vertices.size(0), 3}, at::kDouble));
  sc.faces = s.faces;
  sc.colors = 0.2 + 0.6 * at::rand({s.vertices.size(0), 3}, at::kDouble);
  sc.cams = test::cams_deg({{1.3, 15.0, 20.0}, {1.5, -25.0, 110.0}});
  sc.clip = to_clip_space(sc.vertices, sc.cams.mvp());
  return sc;
}

RasterizeOptions small(bool persp) {
  RasterizeOptions o;
  o.height = o.width = 40;
  o.perspective_correct = persp;
  o.tile_size = 8;
  return o;
}

// Loss through rasterize + interpolate as a function of the clip positions.
void check_bary_gradient(bool persp) {
  const Scene sc = sphere_scene(1, 3);
  const RasterizeOptions o = small(persp);
  const RasterOutput base = rasterize_forward(sc.clip, sc.faces, o);
  const at::Tensor mask = interior_mask(base.face_id).unsqueeze(-1).to(at::kDouble);
  const at::Tensor weight = at::randn({2, o.height, o.width, 3}, at::kDouble) * mask;
  bool faces_stable = true;
  const LossFn loss = [&](const at::Tensor& clip) {
    const RasterOutput r = rasterize(clip, sc.faces, o);
    faces_stable &= at::equal(r.face_id * (mask.squeeze(-1) > 0), base.face_id * (mask.squeeze(-1) > 0));
    return (interpolate(sc.colors, r, sc.faces) * weight).sum().item<double>();
  };
  const at::Tensor clip = sc.clip.detach().clone().set_requires_grad(true);
  (interpolate(sc.colors, rasterize(clip, sc.faces, o), sc.faces) * weight).sum().backward();
  // Step 1e-6 in clip units (~1e-5 px); tolerance 1e-6 absolute + 1e-5 relative.
  expect_matches_fd(loss, sc.clip, clip.grad(), {1e-6, 1e-6, 1e-5});
  EXPECT_TRUE(faces_stable);
}

TEST(Gradients, ScreenSpaceBarycentricsMatchFiniteDifferences) { check_bary_gradient(false); }

TEST(Gradients, PerspectiveCorrectBarycentricsMatchFiniteDifferences) { check_bary_gradient(true); }

TEST(Gradients, InterpolatedAttributesMatchFiniteDifferences) {
  const Scene sc = sphere_scene(1, 4);
  const RasterOutput r = rasterize_forward(sc.clip, sc.faces, small(false));
  const at::Tensor weight = at::randn({2, 40, 40, 3}, at::kDouble);
  const at::Tensor colors = sc.colors.clone().set_requires_grad(true);
  (interpolate(colors, r, sc.faces) * weight).sum().backward();
  const LossFn loss = [&](const at::Tensor& c) { return (interpolate(c, r, sc.faces) * weight).sum().item<double>(); };
  // Linear in the attributes: step 1e-3, tolerance 1e-8.
  expect_matches_fd(loss, sc.colors, colors.grad(), {1e-3, 1e-8, 1e-8});
  // Per-view attributes [B,V,C] reach their own view only.
  const at::Tensor per_view = sc.colors.unsqueeze(0).repeat({2, 1, 1}).set_requires_grad(true);
  (interpolate(per_view, r, sc.faces) * weight).sum().backward();
  EXPECT_TRUE(at::allclose(per_view.grad().sum(0), colors.grad(), 1e-10, 1e-12));
}

TEST(Gradients, FaceNormalsAndFlatGatherMatchFiniteDifferences) {
  const Scene sc = sphere_scene(1, 8);
  const at::Tensor weight = at::randn({sc.faces.size(0), 3}, at::kDouble);
  const at::Tensor v = sc.vertices.clone().set_requires_grad(true);
  (face_normals(v, sc.faces) * weight).sum().backward();
  const LossFn loss = [&](const at::Tensor& x) { return (face_normals(x, sc.faces) * weight).sum().item<double>(); };
  // Smooth away from degenerate faces: step 1e-6, tolerance 1e-7 + 1e-6 relative.
  expect_matches_fd(loss, sc.vertices, v.grad(), {1e-6, 1e-7, 1e-6});
  const at::Tensor n = face_normals(sc.vertices, sc.faces);
  EXPECT_TRUE(at::allclose(n.norm(2, 1), at::ones({sc.faces.size(0)}, at::kDouble), 1e-9, 1e-9));

  const RasterOutput r = rasterize_forward(sc.clip, sc.faces, small(false));
  const at::Tensor fa = at::randn({sc.faces.size(0), 2}, at::kDouble).set_requires_grad(true);
  const at::Tensor w2 = at::randn({2, 40, 40, 2}, at::kDouble);
  (gather_face_attributes(fa, r.face_id) * w2).sum().backward();
  const LossFn by_attr = [&](const at::Tensor& x) { return (gather_face_attributes(x, r.face_id) * w2).sum().item<double>(); };
  expect_matches_fd(by_attr, fa.detach(), fa.grad(), {1e-3, 1e-8, 1e-8});
}

TEST(Gradients, FusedShShadingMatchesFiniteDifferences) {
  at::manual_seed(9);
  const int64_t b = 2, h = 5, w = 6;
  const at::Tensor rgb = 0.1 + 0.8 * at::rand({b, h, w, 3}, at::kDouble);
  const at::Tensor n = at::randn({b, h, w, 3}, at::kDouble);
  const at::Tensor normals = n / n.norm(2, -1, true);
  const at::Tensor rot = test::cams_deg({{1.5, 20.0, 30.0}, {1.5, -40.0, 200.0}}).view.slice(1, 0, 3).slice(2, 0, 3);
  at::Tensor fid = at::zeros({b, h, w}, at::kLong);
  fid[0][1][2] = -1;  // one background pixel
  const ShCoefficients sh = {0.8, 0.3, 0.5, 0.4, 0.2, -0.1, 0.15, 0.1, -0.2};
  const at::Tensor weight = at::randn({b, h, w, 3}, at::kDouble);
  const auto eval = [&](const at::Tensor& c, const at::Tensor& nn) {
    return (shade_sh(c, nn, rot, fid, {0.2, 0.4, 0.6}, sh) * weight).sum();
  };
  // Matches the unfused reference.
  const at::Tensor cam = at::matmul(normals.view({b, h * w, 3}), rot.to(at::kDouble).transpose(1, 2)).view({b, h, w, 3});
  const at::Tensor ref = at::clamp(at::clamp(rgb, 0, 1) * sh_lighting(cam, sh).unsqueeze(-1), 0, 1);
  const at::Tensor out = shade_sh(rgb, normals, rot, fid, {0.2, 0.4, 0.6}, sh);
  EXPECT_TRUE(at::allclose(out[1], ref[1], 1e-6, 1e-6));
  EXPECT_NEAR(out[0][1][2][2].item<double>(), 0.6, 1e-12);
  const at::Tensor c = rgb.clone().set_requires_grad(true), nn = normals.clone().set_requires_grad(true);
  eval(c, nn).backward();
  // Smooth away from the clamps: step 1e-6, tolerance 1e-7 + 1e-6 relative.
  expect_matches_fd([&](const at::Tensor& x) { return eval(x, normals).item<double>(); }, rgb, c.grad(),
                    {1e-6, 1e-7, 1e-6});
  expect_matches_fd([&](const at::Tensor& x) { return eval(rgb, x).item<double>(); }, normals, nn.grad(),
                    {1e-6, 1e-7, 1e-6});
}

TEST(Gradients, ShadedRenderMatchesFiniteDifferencesForPositionsAndColors) {
  const Scene sc = sphere_scene(1, 5);
  RenderOptions o;
  o.size = 40;
  o.antialias = false;
  o.background = {0.3, 0.6, 0.9};
  const RenderResult base = render(sc.vertices, sc.faces, sc.colors, sc.cams, o);
  const at::Tensor mask = interior_mask(base.raster.face_id).unsqueeze(1).to(at::kDouble);
  ASSERT_GT(mask.sum().item<double>(), 50);
  const at::Tensor weight = at::randn({2, 3, 40, 40}, at::kDouble) * mask;
  bool faces_stable = true;
  const auto eval = [&](const at::Tensor& v, const at::Tensor& c) {
    const RenderResult r = render(v, sc.faces, c, sc.cams, o);
    faces_stable &= at::equal(r.raster.face_id * (mask.squeeze(1) > 0), base.raster.face_id * (mask.squeeze(1) > 0));
    return (r.image * weight).sum();
  };
  const at::Tensor v = sc.vertices.clone().set_requires_grad(true), c = sc.colors.clone().set_requires_grad(true);
  eval(v, c).backward();
  // Positions act through barycentrics and face normals: step 1e-6, tolerance 1e-6 + 1e-5 relative.
  expect_matches_fd([&](const at::Tensor& x) { return eval(x, sc.colors).item<double>(); }, sc.vertices, v.grad(),
                    {1e-6, 1e-6, 1e-5});
  expect_matches_fd([&](const at::Tensor& x) { return eval(sc.vertices, x).item<double>(); }, sc.colors, c.grad(),
                    {1e-4, 1e-8, 1e-6});
  EXPECT_TRUE(faces_stable);
}

TEST(Gradients, AntialiasMatchesFiniteDifferencesAtSilhouettes) {
  const Scene sc = sphere_scene(2, 6);
  RasterizeOptions o = small(false);
  o.height = o.width = 24;
  const RasterOutput r = rasterize_forward(sc.clip, sc.faces, o);
  const EdgeTopology topo = build_edge_topology(sc.faces, sc.vertices.size(0));
  const at::Tensor color = at::rand({2, 24, 24, 3}, at::kDouble);
  const at::Tensor weight = at::randn({2, 24, 24, 3}, at::kDouble);
  // The raster (visibility) is held fixed: this checks the op's own gradient.
  const auto eval = [&](const at::Tensor& c, const at::Tensor& clip) {
    return (antialias(c, r, clip, sc.faces, topo) * weight).sum();
  };
  ASSERT_GT((antialias(color, r, sc.clip, sc.faces, topo) - color).abs().gt(1e-9).sum().item<int64_t>(), 20)
      << "the sphere's silhouette should blend some pixels";
  const at::Tensor c = color.clone().set_requires_grad(true), clip = sc.clip.clone().set_requires_grad(true);
  eval(c, clip).backward();
  // Crossing parameters are smooth in the edge vertices: step 1e-7, tolerance 1e-6 + 1e-5 relative.
  const at::Tensor g = clip.grad();
  EXPECT_GT(g.abs().gt(1e-6).sum().item<int64_t>(), 10);
  const LossFn by_clip = [&](const at::Tensor& x) { return eval(color, x).item<double>(); };
  const at::Tensor flat = sc.clip.reshape({-1});
  for (int64_t i = 0; i < flat.numel(); ++i) {
    if (g.reshape({-1})[i].item<double>() == 0.0 && i % 7) continue;  // all non-zero entries, some zero ones
    at::Tensor p = flat.clone(), m = flat.clone();
    p[i] += 1e-7;
    m[i] -= 1e-7;
    const double fd = (by_clip(p.view(sc.clip.sizes())) - by_clip(m.view(sc.clip.sizes()))) / 2e-7;
    const double a = g.reshape({-1})[i].item<double>();
    ASSERT_NEAR(fd, a, 1e-6 + 1e-5 * std::abs(a)) << "clip entry " << i;
  }
  // Linear in the colors: step 1e-3, tolerance 1e-8 (sampled entries).
  const at::Tensor gc = c.grad().reshape({-1});
  const at::Tensor cf = color.reshape({-1});
  for (int64_t i = 0; i < cf.numel(); i += 5) {
    at::Tensor p = cf.clone(), m = cf.clone();
    p[i] += 1e-3;
    m[i] -= 1e-3;
    const double fd = (eval(p.view(color.sizes()), sc.clip).item<double>() -
                       eval(m.view(color.sizes()), sc.clip).item<double>()) / 2e-3;
    ASSERT_NEAR(fd, gc[i].item<double>(), 1e-8) << "color entry " << i;
  }
}

// A white square on black: after antialiasing, a row's sum is the exact
// width of the square in pixels, whatever the sub-pixel edge positions.
TEST(Gradients, AntialiasGivesExactEdgeCoverage) {
  const int64_t n = 32;
  const double x0 = -0.43, x1 = 0.31, y0 = -0.52, y1 = 0.47;  // NDC, edges between pixel centers
  const at::Tensor clip = test::ndc_clip({{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}});
  const at::Tensor faces = test::faces_of({{0, 1, 2}, {0, 2, 3}});
  RasterizeOptions o = small(false);
  o.height = o.width = n;
  const RasterOutput r = rasterize_forward(clip, faces, o);
  const at::Tensor mask = (r.face_id >= 0).unsqueeze(-1).to(at::kDouble);
  const at::Tensor aa = antialias(mask, r, clip, faces, build_edge_topology(faces, 4)).squeeze(-1)[0];
  const double width_px = (x1 - x0) / 2 * n, height_px = (y1 - y0) / 2 * n;
  for (int64_t row = 12; row < 20; ++row) EXPECT_NEAR(aa[row].sum().item<double>(), width_px, 1e-9) << row;
  for (int64_t col = 12; col < 20; ++col)
    EXPECT_NEAR(aa.select(1, col).sum().item<double>(), height_px, 1e-9) << col;
}

// Moving a flat square sideways: without antialiasing the loss is piecewise
// constant (zero gradient); with it the autograd slope matches the slope of
// the rendered loss.
TEST(Gradients, SilhouetteGradientsMoveTheLossContinuously) {
  const int64_t n = 32;
  const at::Tensor base = test::ndc_clip({{-0.43, -0.52, 0}, {0.31, -0.52, 0}, {0.31, 0.47, 0}, {-0.43, 0.47, 0}});
  const at::Tensor faces = test::faces_of({{0, 1, 2}, {0, 2, 3}});
  const EdgeTopology topo = build_edge_topology(faces, 4);
  RasterizeOptions o = small(false);
  o.height = o.width = n;
  const at::Tensor ramp = at::arange(n, at::kDouble).view({1, 1, n, 1});
  const auto loss = [&](const at::Tensor& shift, bool aa) {
    const at::Tensor clip = base + at::stack({shift, at::zeros_like(shift), at::zeros_like(shift),
                                              at::zeros_like(shift)}).view({1, 1, 4});
    const RasterOutput r = rasterize(clip, faces, o);
    const at::Tensor mask = (r.face_id >= 0).unsqueeze(-1).to(at::kDouble);
    const at::Tensor img = mask * 0.25 + (1 - mask) * 1.0;
    return ((aa ? antialias(img, r, clip, faces, topo) : img) * ramp).sum();
  };
  const double h = 2e-3;  // 0.03 px: no pixel center is crossed
  const auto slope = [&](bool aa) {
    return (loss(at::full({}, h, at::kDouble), aa).item<double>() -
            loss(at::full({}, -h, at::kDouble), aa).item<double>()) / (2 * h);
  };
  EXPECT_EQ(slope(false), 0.0);  // hard visibility: nothing to differentiate
  const at::Tensor s = at::zeros({}, at::kDouble).set_requires_grad(true);
  loss(s, true).backward();
  const double fd = slope(true);
  EXPECT_GT(std::abs(fd), 10.0);
  EXPECT_NEAR(s.grad().item<double>(), fd, 1e-6 + 1e-6 * std::abs(fd));
}

}  // namespace
}  // namespace r3m
