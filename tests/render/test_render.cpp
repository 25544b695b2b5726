// Renderer pipeline: SH known values, compositing, orientation, modes, PNG output, CLI.
#include <ATen/ATen.h>
#include <gtest/gtest.h>
#include <stb_image.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "r3m/core/errors.h"
#include "r3m/render/image_io.h"
#include "r3m/render/renderer.h"
#include "render_test_util.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;

TEST(Shading, FaceTowardsTheCameraGetsKnownShLighting) {
  // 0.28209479 + 0.48860251 = 0.7707 (the issue quotes 0.7713; that is within 1e-3).
  const at::Tensor n = at::tensor({0.0, 0.0, 1.0}, at::kDouble);
  EXPECT_NEAR(sh_lighting(n).item<double>(), 0.7706973, 1e-7);
  EXPECT_NEAR(sh_lighting(n).item<double>(), 0.7713, 1e-3);
  const at::Tensor diag = at::tensor({1.0, 1.0, 1.0}, at::kDouble) / std::sqrt(3.0);
  EXPECT_NEAR(sh_lighting(diag).item<double>(), 0.28209479 + 0.48860251 * std::sqrt(3.0), 1e-7);
  ShCoefficients band2{};
  band2[6] = 1.0;  // 0.9461747 z^2 - 0.3153916
  EXPECT_NEAR(sh_lighting(n, band2).item<double>(), 0.9461747 - 0.3153916, 1e-6);
}

// A white square facing the camera renders as SH(0,0,1) on the background.
TEST(Render, SquareFacingTheCameraIsLitAndComposited) {
  const at::Tensor v = at::tensor({0.0, -0.3, -0.3, 0.0, 0.3, -0.3, 0.0, 0.3, 0.3, 0.0, -0.3, 0.3}, at::kFloat).view({4, 3});
  // Seen from +x (camera x axis = world -z) the counter-clockwise order is (0,1,2), (0,2,3).
  const at::Tensor faces = test::faces_of({{0, 1, 2}, {0, 2, 3}});
  RenderOptions o;
  o.size = 32;
  o.antialias = false;
  o.background = {0.1, 0.2, 0.3};
  const RenderResult r = render(v, faces, at::ones({4, 3}), test::cams_deg({{1.5, 0.0, 0.0}}), o);
  ASSERT_EQ(r.image.sizes(), (at::IntArrayRef{1, 3, 32, 32}));
  EXPECT_EQ(r.image.scalar_type(), at::kFloat);
  const at::Tensor covered = r.raster.face_id[0] >= 0;
  ASSERT_GT(covered.sum().item<int64_t>(), 100);
  for (int c = 0; c < 3; ++c) {
    const at::Tensor ch = r.image[0][c];
    EXPECT_LT((ch.masked_select(covered) - 0.7706973f).abs().max().item<float>(), 1e-5);
    EXPECT_LT((ch.masked_select(~covered) - static_cast<float>(o.background[c])).abs().max().item<float>(), 1e-6);
  }
}

// Row 0 is the top: a mesh above the camera's axis shows in the upper rows.
TEST(Render, ImageRowZeroIsTheTop) {
  const MeshTensors s = test::icosphere_tensors(2, 0.2f);
  RenderOptions o;
  o.size = 32;
  const RenderResult r = render(s.vertices + at::tensor({0.f, 0.4f, 0.f}), s.faces, {},
                                test::cams_deg({{1.5, 0.0, 0.0}}), o);
  const at::Tensor rows = (r.raster.face_id[0] >= 0).any(1);
  EXPECT_GT(rows.slice(0, 0, 16).sum().item<int64_t>(), 5);
  EXPECT_EQ(rows.slice(0, 16).sum().item<int64_t>(), 0);
}

TEST(Render, EveryModeGivesFiniteImagesInRange) {
  const MeshTensors s = test::icosphere_tensors(2);
  const Cameras cams = test::cams_deg({{1.5, 10.0, 0.0}, {1.5, 40.0, 200.0}});
  for (RenderMode m : {RenderMode::Shaded, RenderMode::Normals, RenderMode::Depth, RenderMode::FaceId}) {
    RenderOptions o;
    o.size = 24;
    o.mode = m;
    const at::Tensor img = render(s.vertices, s.faces, {}, cams, o).image;
    EXPECT_TRUE(at::isfinite(img).all().item<bool>());
    EXPECT_GE(img.min().item<float>(), 0.f);
    EXPECT_LE(img.max().item<float>(), 1.f) << "mode " << static_cast<int>(m);
    EXPECT_GT(img.std().item<float>(), 0.01f) << "mode " << static_cast<int>(m);
  }
}

TEST(Render, GradientsStayFiniteForDegenerateAndNearPlaneFaces) {
  MeshTensors s = test::icosphere_tensors(1);
  at::Tensor v = s.vertices.clone();
  v[1] = v[0];  // collapses every face around vertex 0 into degenerate ones
  v = v.set_requires_grad(true);
  const at::Tensor colors = at::full({v.size(0), 3}, 0.5f).set_requires_grad(true);
  RenderOptions o;
  o.size = 24;
  o.cull_backfaces = false;
  const Cameras cams = test::cams_deg({{1.5, 0.0, 0.0}, {0.45, 0.0, 30.0}, {1.5, 0.0, 180.0}});
  const RenderResult r = render(v * at::tensor({1.f, 1.f, 1.f}) + at::tensor({0.f, 0.f, 0.f}), s.faces, colors, cams, o);
  r.image.sum().backward();
  EXPECT_TRUE(at::isfinite(r.image).all().item<bool>());
  EXPECT_TRUE(at::isfinite(v.grad()).all().item<bool>());
  EXPECT_TRUE(at::isfinite(colors.grad()).all().item<bool>());
}

TEST(ImageIo, WritePngRoundTripsPixels) {
  const fs::path dir = fs::temp_directory_path() / "r3m_render_png_test";
  fs::create_directories(dir);
  at::Tensor img = at::zeros({3, 4, 5});
  img[0][0][0] = 1.0f;  // top-left red
  img[2][3][4] = 0.5f;  // bottom-right half blue
  write_png(dir / "a.png", img);
  int w = 0, h = 0, c = 0;
  unsigned char* px = stbi_load((dir / "a.png").c_str(), &w, &h, &c, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 5);
  EXPECT_EQ(h, 4);
  EXPECT_EQ(px[0], 255);
  EXPECT_EQ(px[(3 * 5 + 4) * 3 + 2], 128);
  EXPECT_EQ(px[(3 * 5 + 4) * 3 + 0], 0);
  stbi_image_free(px);
  EXPECT_THROW(write_png(dir / "b.png", at::zeros({4, 4})), InputError);
  EXPECT_FALSE(fs::exists(dir / "b.png"));
  fs::remove_all(dir);
}

#ifdef R3M_CLI_PATH
int run_cli(const std::string& args) {
  const int status = std::system((std::string(R3M_CLI_PATH) + " " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CliRender, WritesViewsAndJsonOrNothingOnBadInput) {
  const fs::path dir = fs::temp_directory_path() / "r3m_cli_render_test";
  fs::remove_all(dir);
  const std::string mesh = std::string(R3M_SHARED_DATA) + "/meshes/suzanne.obj";
  ASSERT_EQ(run_cli("render " + mesh + " --out " + dir.string() + " --size 48 --azim 0,90 --elev 10"), 0);
  EXPECT_TRUE(fs::exists(dir / "view_000.png"));
  EXPECT_TRUE(fs::exists(dir / "view_001.png"));
  std::ifstream in(dir / "views.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["views"].size(), 2u);
  EXPECT_NEAR(j["views"][1]["azim_deg"].get<double>(), 90.0, 1e-4);
  EXPECT_NEAR(j["views"][1]["eye"][2].get<double>(), 1.5 * std::cos(10 * 3.14159265358979 / 180), 1e-4);
  fs::remove_all(dir);
  EXPECT_EQ(run_cli("render " + mesh + " --out " + dir.string() + " --azim 0,90 --elev 1,2,3"), 2);
  EXPECT_EQ(run_cli("render " + mesh + " --out " + dir.string() + " --mode glossy"), 2);
  EXPECT_EQ(run_cli("render " + mesh + " --out " + dir.string() + " --background 1,1"), 2);
  EXPECT_EQ(run_cli("render /nonexistent/mesh.obj --out " + dir.string()), 2);
  EXPECT_FALSE(fs::exists(dir));
}
#endif

}  // namespace
}  // namespace r3m
