// Cross-check of the rasterizer's visibility against OpenGL (OSMesa,
// llvmpipe): same meshes, same cameras, face id encoded as a flat color.
#include <GL/osmesa.h>
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/render/camera.h"
#include "r3m/render/rasterize.h"
#include "render_test_util.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kSize = 256;

struct ContextDeleter {
  void operator()(osmesa_context* c) const { OSMesaDestroyContext(c); }
};

void load_matrix(const at::Tensor& m) {
  const at::Tensor col_major = m.to(at::kDouble).t().contiguous();  // OpenGL reads column-major
  glLoadMatrixd(col_major.data_ptr<double>());
}

// Face ids [H,W] int64 (row 0 at the top, -1 background) rendered by OpenGL.
at::Tensor render_gl(const MeshTensors& mesh, const at::Tensor& view, const at::Tensor& proj) {
  std::unique_ptr<osmesa_context, ContextDeleter> ctx(OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr));
  if (!ctx) throw std::runtime_error("OSMesaCreateContextExt failed");
  std::vector<unsigned char> buf(kSize * kSize * 4);
  if (!OSMesaMakeCurrent(ctx.get(), buf.data(), GL_UNSIGNED_BYTE, kSize, kSize))
    throw std::runtime_error("OSMesaMakeCurrent failed");
  glViewport(0, 0, kSize, kSize);
  glDisable(GL_DITHER);
  glDisable(GL_LIGHTING);
  glShadeModel(GL_FLAT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  load_matrix(proj);
  glMatrixMode(GL_MODELVIEW);
  load_matrix(view);
  const auto v = mesh.vertices.accessor<float, 2>();
  const auto f = mesh.faces.accessor<int64_t, 2>();
  glBegin(GL_TRIANGLES);
  for (int64_t i = 0; i < f.size(0); ++i) {
    const int64_t id = i + 1;
    glColor3ub(id & 255, (id >> 8) & 255, (id >> 16) & 255);
    for (int k = 0; k < 3; ++k) glVertex3f(v[f[i][k]][0], v[f[i][k]][1], v[f[i][k]][2]);
  }
  glEnd();
  glFinish();
  at::Tensor ids = at::empty({kSize, kSize}, at::kLong);
  for (int64_t j = 0; j < kSize; ++j)  // OSMesa buffers are bottom-up
    for (int64_t i = 0; i < kSize; ++i) {
      const unsigned char* p = &buf[(j * kSize + i) * 4];
      ids[kSize - 1 - j][i] = static_cast<int64_t>(p[0] | (p[1] << 8) | (p[2] << 16)) - 1;
    }
  return ids;
}

// Pixels whose 3x3 neighbourhood has a single id in both images.
at::Tensor non_edge(const at::Tensor& a, const at::Tensor& b) {
  auto flat = [](const at::Tensor& t) {
    const at::Tensor f = t.unsqueeze(0).unsqueeze(0).to(at::kDouble);
    return (at::max_pool2d(f, 3, 1, 1) == -at::max_pool2d(-f, 3, 1, 1)).squeeze(0).squeeze(0);
  };
  return flat(a) & flat(b);
}

TEST(OsMesaCrossCheck, FaceIdsAgreeWithOpenGLOnEverySharedMesh) {
  const fs::path dir = fs::path(R3M_SHARED_DATA) / "meshes";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  const Cameras cams = test::cams_deg({{1.5, 20.0, 30.0}, {1.5, -10.0, 160.0}, {1.3, 60.0, 270.0}});
  RasterizeOptions o;
  o.height = o.width = kSize;
  int meshes = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".obj") continue;
    ++meshes;
    BuiltMesh built = load_mesh(entry.path());
    normalize(built.mesh);
    const MeshTensors t = to_tensors(built.mesh);
    const RasterOutput ours = rasterize_forward(to_clip_space(t.vertices, cams.mvp()), t.faces, o);
    int64_t covered_views = 0;
    for (int64_t b = 0; b < cams.size(); ++b) {
      const at::Tensor gl = render_gl(t, cams.view[b], cams.proj[b]);
      const at::Tensor mine = ours.face_id[b];
      const at::Tensor covered = (gl >= 0) | (mine >= 0);
      const int64_t n = covered.sum().item<int64_t>();
      if (n == 0) continue;  // every face culled in both (e.g. a one-sided mesh seen from behind)
      ++covered_views;
      // The issue asks for >= 99.5 % with edge pixels excluded; this scores
      // every covered pixel, edge pixels included, which is stricter.
      const double agree = (gl == mine).masked_select(covered).to(at::kDouble).mean().item<double>();
      EXPECT_GE(agree, 0.995) << entry.path().filename() << " view " << b << ": " << n << " pixels";
      const at::Tensor interior = non_edge(gl, mine) & covered;
      if (interior.sum().item<int64_t>() > 0) {
        EXPECT_GE((gl == mine).masked_select(interior).to(at::kDouble).mean().item<double>(), 0.995);
      }
      EXPECT_LE(std::abs((gl >= 0).sum().item<int64_t>() - (mine >= 0).sum().item<int64_t>()), n / 1000 + 1)
          << entry.path().filename() << " view " << b << ": coverage differs";
    }
    EXPECT_GE(covered_views, 1) << entry.path().filename();
  }
  EXPECT_GE(meshes, 1);
}

}  // namespace
}  // namespace r3m
