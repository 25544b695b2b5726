// Rasterizer kernel tests: coverage, fill rule, culling, robustness, known values.
#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include <cmath>

#include "r3m/core/errors.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/interpolate.h"
#include "r3m/render/rasterize.h"
#include "render_test_util.h"

namespace r3m {
namespace {

RasterizeOptions opts(int64_t size, bool cull = true) {
  RasterizeOptions o;
  o.height = o.width = size;
  o.cull_backfaces = cull;
  o.tile_size = 8;  // several tiles even on small images
  return o;
}

double pixel_center(int64_t i, int64_t n) { return (2.0 * static_cast<double>(i) + 1.0) / static_cast<double>(n) - 1.0; }

TEST(Rasterize, CubeHeadOnCoversTheAnalyticArea) {
  const MeshTensors cube = to_tensors(make_cube(1.0f));
  const Cameras cam = test::cams_deg({{2.0, 0.0, 0.0}});
  const int64_t n = 200;
  const RasterOutput r = rasterize_forward(to_clip_space(cube.vertices, cam.mvp()), cube.faces, opts(n));
  // The face x = 0.5 at depth 1.5 spans 0.5/1.5 * cot(30 deg) NDC units either side.
  const double side_px = 0.5 / 1.5 / std::tan(3.14159265358979323846 / 6) * n;
  const int64_t covered = (r.face_id >= 0).sum().item<int64_t>();
  // Pixel-center sampling: within one pixel row and one column of the analytic area.
  EXPECT_NEAR(static_cast<double>(covered), side_px * side_px, 2 * side_px + 1);
  const int64_t rows = (r.face_id >= 0).any(1).sum().item<int64_t>();
  const int64_t cols = (r.face_id >= 0).any(2).sum().item<int64_t>();
  EXPECT_NEAR(static_cast<double>(rows), side_px, 1.0);
  EXPECT_NEAR(static_cast<double>(cols), side_px, 1.0);
  EXPECT_EQ(covered, rows * cols);  // a square of pixels
  // Only the two triangles of the front face are visible.
  const at::Tensor ids = std::get<0>(at::_unique(r.face_id.masked_select(r.face_id >= 0)));
  EXPECT_EQ(ids.numel(), 2);
}

// A grid of triangles whose vertices sit on pixel centers, so edges run
// exactly through centers: each center inside the grid must be covered by
// exactly one triangle (no cracks, no double coverage).
TEST(Rasterize, FillRuleCoversSharedEdgesExactlyOnce) {
  const int64_t n = 40, cells = 6;
  const int64_t px[cells + 1] = {3, 7, 12, 18, 22, 29, 35};
  std::vector<std::array<double, 3>> p;
  for (int64_t y = 0; y <= cells; ++y)
    for (int64_t x = 0; x <= cells; ++x) p.push_back({pixel_center(px[x], n), pixel_center(px[y], n), 0.0});
  std::vector<std::array<int64_t, 3>> f;
  for (int64_t y = 0; y < cells; ++y)
    for (int64_t x = 0; x < cells; ++x) {
      const int64_t a = y * (cells + 1) + x, b = a + 1, c = a + cells + 1, d = c + 1;
      if ((x + y) % 2) f.insert(f.end(), {{a, b, d}, {a, d, c}});
      else f.insert(f.end(), {{a, b, c}, {b, d, c}});
    }
  const at::Tensor clip = test::ndc_clip(p), faces = test::faces_of(f);
  for (bool cull : {true, false}) {
    at::Tensor count = at::zeros({n, n}, at::kLong);
    for (int64_t i = 0; i < faces.size(0); ++i)
      count += (rasterize_forward(clip, faces.slice(0, i, i + 1), opts(n, cull)).face_id[0] >= 0).to(at::kLong);
    EXPECT_LE(count.max().item<int64_t>(), 1) << "double coverage, cull " << cull;
    const at::Tensor all = rasterize_forward(clip, faces, opts(n, cull)).face_id[0] >= 0;
    EXPECT_TRUE(at::equal(all, count > 0));
    // Top-left rule: the left and top sides are in, the right and bottom out.
    EXPECT_EQ(all.sum().item<int64_t>(), (px[cells] - px[0]) * (px[cells] - px[0]));
  }
}

TEST(Rasterize, BackFacesAreCulledOnlyWhenAsked) {
  const at::Tensor clip = test::ndc_clip({{-0.5, -0.5, 0}, {0.5, -0.5, 0}, {0, 0.5, 0}});
  const at::Tensor ccw = test::faces_of({{0, 1, 2}}), cw = test::faces_of({{0, 2, 1}});
  const RasterOutput front = rasterize_forward(clip, ccw, opts(32));
  EXPECT_GT((front.face_id >= 0).sum().item<int64_t>(), 100);
  EXPECT_EQ((rasterize_forward(clip, cw, opts(32)).face_id >= 0).sum().item<int64_t>(), 0);
  const RasterOutput back = rasterize_forward(clip, cw, opts(32, false));
  EXPECT_TRUE(at::equal(back.face_id, front.face_id));
  // Barycentrics follow the face's own vertex order: slots 1 and 2 swap.
  EXPECT_TRUE(at::allclose(back.bary.index_select(3, at::tensor({0, 2, 1}, at::kLong)), front.bary));
}

TEST(Rasterize, BarycentricsAndDepthOnAKnownTriangle) {
  const at::Tensor clip = test::ndc_clip({{-1, -1, 0.2}, {1, -1, 0.2}, {-1, 1, 0.6}});
  const RasterOutput r = rasterize_forward(clip, test::faces_of({{0, 1, 2}}), opts(16));
  // Output row 0 is the top: the triangle's corner at NDC (-1,1) is top-left.
  EXPECT_EQ(r.face_id[0][1][0].item<int64_t>(), 0);
  EXPECT_EQ(r.face_id[0][0][0].item<int64_t>(), -1);  // exactly on the hypotenuse
  EXPECT_EQ(r.face_id[0][0][15].item<int64_t>(), -1);
  EXPECT_EQ(r.face_id[0][15][15].item<int64_t>(), -1);  // on the hypotenuse, excluded by the fill rule
  const double x = pixel_center(2, 16), y = pixel_center(16 - 1 - 10, 16);
  const at::Tensor b = r.bary[0][10][2];
  EXPECT_NEAR(b[1].item<double>(), (x + 1) / 2, 1e-12);
  EXPECT_NEAR(b[2].item<double>(), (y + 1) / 2, 1e-12);
  EXPECT_NEAR(b.sum().item<double>(), 1.0, 1e-12);
  EXPECT_NEAR(r.depth[0][10][2].item<double>(), 1.0, 1e-12);  // w = 1
}

TEST(Rasterize, NearerFaceWins) {
  const at::Tensor clip = test::ndc_clip({{-1, -1, 0.5}, {1, -1, 0.5}, {0, 1, 0.5}, {-1, -1, -0.5}, {1, -1, -0.5},
                                          {0, 1, -0.5}});
  const RasterOutput r = rasterize_forward(clip, test::faces_of({{0, 1, 2}, {3, 4, 5}}), opts(16));
  const at::Tensor ids = r.face_id.masked_select(r.face_id >= 0);
  EXPECT_TRUE(at::all(ids == 1).item<bool>());
}

TEST(Rasterize, PerspectiveCorrectBarycentricsInterpolateDepthExactly) {
  const MeshTensors s = test::icosphere_tensors(2);
  const Cameras cam = test::cams_deg({{1.2, 20.0, 30.0}});
  const at::Tensor clip = to_clip_space(s.vertices.to(at::kDouble), cam.mvp());
  RasterizeOptions o = opts(48);
  o.perspective_correct = true;
  const RasterOutput r = rasterize_forward(clip, s.faces, o);
  // Interpolating w perspective-correctly gives the depth (1 / sum b_k / w_k).
  const at::Tensor w = interpolate(clip[0].select(1, 3).unsqueeze(1).contiguous(), r, s.faces).squeeze(-1);
  const at::Tensor mask = r.face_id >= 0;
  ASSERT_GT(mask.sum().item<int64_t>(), 500);
  EXPECT_LT((w - r.depth).masked_select(mask).abs().max().item<double>(), 1e-9);
  const at::Tensor sums = r.bary.sum(3).masked_select(mask);
  EXPECT_LT((sums - 1).abs().max().item<double>(), 1e-9);
}

TEST(Rasterize, EmptyViewsDegenerateFacesAndNearPlaneAreSafe) {
  const MeshTensors s = test::icosphere_tensors(1);
  // Camera looking away: move the sphere behind the eye.
  const Cameras cam = test::cams_deg({{1.5, 0.0, 0.0}});
  const RasterOutput behind = rasterize_forward(to_clip_space(s.vertices + at::tensor({3.0f, 0.f, 0.f}), cam.mvp()),
                                                s.faces, opts(32));
  EXPECT_EQ((behind.face_id >= 0).sum().item<int64_t>(), 0);
  EXPECT_EQ(behind.depth.abs().sum().item<float>(), 0.f);
  const RasterOutput aside = rasterize_forward(to_clip_space(s.vertices + at::tensor({0.f, 5.f, 0.f}), cam.mvp()),
                                               s.faces, opts(32));
  EXPECT_EQ((aside.face_id >= 0).sum().item<int64_t>(), 0);
  // Collinear and repeated-vertex triangles cover nothing.
  const at::Tensor clip = test::ndc_clip({{-0.5, -0.5, 0}, {0.5, 0.5, 0}, {0, 0, 0}, {0.2, -0.7, 0}});
  const RasterOutput deg = rasterize_forward(clip, test::faces_of({{0, 1, 2}, {3, 3, 1}, {0, 0, 0}}), opts(32, false));
  EXPECT_EQ((deg.face_id >= 0).sum().item<int64_t>(), 0);
  // The camera inside the sphere: faces cross the near plane and the eye plane.
  const Cameras inside = test::cams_deg({{0.45, 10.0, 0.0}});
  const RasterOutput near = rasterize_forward(to_clip_space(s.vertices, inside.mvp()), s.faces, opts(32, false));
  EXPECT_TRUE(at::isfinite(near.bary).all().item<bool>());
  EXPECT_TRUE(at::isfinite(near.depth).all().item<bool>());
  EXPECT_GE(near.depth.min().item<float>(), 0.f);
}

TEST(Rasterize, ResultsDoNotDependOnThreadCountOrTiling) {
  const MeshTensors s = test::icosphere_tensors(3);
  const Cameras cam = test::cams_deg({{1.5, 10.0, 20.0}, {1.3, -30.0, 140.0}});
  const at::Tensor clip = to_clip_space(s.vertices, cam.mvp());
  const int threads = at::get_num_threads();
  at::set_num_threads(1);
  const RasterOutput one = rasterize_forward(clip, s.faces, opts(64));
  at::set_num_threads(2);
  RasterizeOptions big = opts(64);
  big.tile_size = 64;
  const RasterOutput two = rasterize_forward(clip, s.faces, big);
  at::set_num_threads(threads);
  EXPECT_TRUE(at::equal(one.face_id, two.face_id));
  EXPECT_TRUE(at::equal(one.bary, two.bary));
  EXPECT_TRUE(at::equal(one.depth, two.depth));
}

TEST(Rasterize, BadInputsNameTheTensor) {
  const at::Tensor clip = test::ndc_clip({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  try {
    rasterize_forward(clip, at::zeros({1, 4}, at::kLong), opts(8));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("faces must be int64 [F,3], got [1,4]"), std::string::npos) << e.what();
  }
  EXPECT_THROW(rasterize_forward(clip.slice(2, 0, 3), test::faces_of({{0, 1, 2}}), opts(8)), InputError);
  EXPECT_THROW(rasterize_forward(clip, test::faces_of({{0, 1, 3}}), opts(8)), InputError);
  EXPECT_THROW(rasterize_forward(clip.to(at::kHalf), test::faces_of({{0, 1, 2}}), opts(8)), InputError);
}

}  // namespace
}  // namespace r3m
