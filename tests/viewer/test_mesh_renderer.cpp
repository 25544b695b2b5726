// The viewer's OpenGL layer on an OSMesa context (llvmpipe), checked by pixel
// statistics: coverage against the engine's rasterizer, colors, heatmap,
// markers, wireframe, ghost, buffer re-uploads, the ImGui renderer and the
// read-back orientation. Each test states its statistic and tolerance.
#include <ATen/ATen.h>
#include <gtest/gtest.h>
#include <imgui.h>
#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "gl/colormap.h"
#include "gl/imgui_renderer.h"
#include "gl/mesh_renderer.h"
#include "gl/offscreen_context.h"
#include "gl/shader_sources.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/renderer.h"

namespace r3m::viewer {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 256;
constexpr int kPixels = kSize * kSize;
// A background no lit surface color can equal: coverage = pixels != it.
constexpr glm::vec3 kMagenta{1.0f, 0.0f, 1.0f};

// ---- meshes -----------------------------------------------------------------

struct TestMesh {
  MeshTensors tensors;    // what the engine renders
  MeshGeometry geometry;  // what MeshRenderer uploads (same rows)
};

TestMesh from_mesh(Mesh mesh) {
  normalize(mesh);
  TestMesh out;
  out.tensors = to_tensors(mesh);
  const at::Tensor v = out.tensors.vertices.contiguous();
  out.geometry.positions.assign(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
  const at::Tensor f = out.tensors.faces.to(at::kInt).contiguous();
  out.geometry.faces.assign(f.data_ptr<int32_t>(), f.data_ptr<int32_t>() + f.numel());
  return out;
}

TestMesh shared_mesh(const std::string& name) {
  return from_mesh(load_mesh(fs::path(R3M_SHARED_DATA) / "meshes" / name).mesh);
}

// Scales the (already normalized) positions about the origin.
TestMesh scaled(TestMesh m, float s) {
  for (float& p : m.geometry.positions) p *= s;
  m.tensors.vertices = m.tensors.vertices * s;
  return m;
}

// ---- cameras ----------------------------------------------------------------

struct Camera {
  glm::mat4 view, projection;
  glm::vec3 eye;
  glm::mat4 view_projection() const { return projection * view; }
};

// 60 degree perspective looking at the origin from `direction` at `distance`.
Camera camera_from(glm::vec3 direction, float distance = 2.2f) {
  Camera c;
  c.eye = distance * glm::normalize(direction);
  c.view = glm::lookAt(c.eye, glm::vec3(0.0f), glm::vec3(0.0f, 1.0f, 0.0f));
  c.projection = glm::perspective(glm::radians(60.0f), 1.0f, 0.1f, 10.0f);
  return c;
}
Camera front_camera() { return camera_from({0.0f, 0.0f, 1.0f}); }     // world x = image x, y = image y
Camera oblique_camera() { return camera_from({0.45f, 0.3f, 1.0f}); }  // shows depth and facets

at::Tensor to_tensor(const glm::mat4& m) {  // glm is column-major: m[col][row]
  at::Tensor t = at::empty({1, 4, 4}, at::kFloat);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t[0][r][c] = m[c][r];
  return t;
}

// Pixel position (x right, y down from the top row) of a world point.
glm::vec2 project(const Camera& cam, glm::vec3 p) {
  const glm::vec4 clip = cam.view_projection() * glm::vec4(p, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return {(ndc.x * 0.5f + 0.5f) * kSize, (0.5f - ndc.y * 0.5f) * kSize};
}

// ---- images -----------------------------------------------------------------

struct Image {
  std::vector<std::uint8_t> rgb;  // top-down
  int width = kSize, height = kSize;
  glm::vec3 at(int x, int y) const {
    const std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * width + x) * 3];
    return glm::vec3(p[0], p[1], p[2]) / 255.0f;
  }
  bool equals(int x, int y, glm::vec3 c, float tol = 1.5f / 255.0f) const {
    const glm::vec3 d = glm::abs(at(x, y) - c);
    return d.x <= tol && d.y <= tol && d.z <= tol;
  }
};

float luminance(glm::vec3 c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

std::vector<bool> covered(const Image& img, glm::vec3 background) {
  std::vector<bool> mask(static_cast<std::size_t>(img.width) * img.height);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      mask[static_cast<std::size_t>(y) * img.width + x] = !img.equals(x, y, background);
  return mask;
}

std::size_t count(const std::vector<bool>& mask) {
  return static_cast<std::size_t>(std::count(mask.begin(), mask.end(), true));
}

void write_png(const std::string& name, const Image& img) {
  const fs::path dir = R3M_RENDER_OUTPUT;  // in the build tree
  fs::create_directories(dir);
  stbi_write_png((dir / name).c_str(), img.width, img.height, 3, img.rgb.data(), img.width * 3);
}

// Coverage of the engine's rasterizer (row 0 at the top) with the same
// matrices; back faces are NOT culled, as in MeshRenderer (open meshes show
// their inside).
std::vector<bool> engine_coverage(const TestMesh& m, const Camera& cam) {
  Cameras cams;
  cams.view = to_tensor(cam.view);
  cams.proj = to_tensor(cam.projection);
  cams.eye = at::tensor({cam.eye.x, cam.eye.y, cam.eye.z}, at::kFloat).view({1, 3});
  RenderOptions o;
  o.size = kSize;
  o.mode = RenderMode::FaceId;
  o.cull_backfaces = false;
  o.antialias = false;
  const at::Tensor ids = render(m.tensors.vertices, m.tensors.faces, {}, cams, o).raster.face_id[0].contiguous();
  const int64_t* p = ids.data_ptr<int64_t>();
  std::vector<bool> mask(static_cast<std::size_t>(kPixels));
  for (int i = 0; i < kPixels; ++i) mask[static_cast<std::size_t>(i)] = p[i] >= 0;
  return mask;
}

std::size_t mismatches(const std::vector<bool>& a, const std::vector<bool>& b) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

// ---- fixture ----------------------------------------------------------------

class MeshRendererTest : public ::testing::Test {
 protected:
  OffscreenContext context{kSize, kSize};
  const GlApi& gl = context.gl();
  MeshRenderer renderer{gl};

  Image draw(const Camera& cam, const DrawOptions& options) {
    renderer.draw(cam.view_projection(), {0, 0, kSize, kSize}, options);
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    return Image{context.read_rgb()};
  }
};

DrawOptions on(glm::vec3 background, Surface surface = Surface::Colors) {
  DrawOptions o;
  o.background = background;
  o.surface = surface;
  return o;
}

// 1. Coverage of the Colors render equals the engine rasterizer's with the
// same matrices, culling off in both. Both sample pixel centers with a
// top-left rule, so only pixels on silhouette edges can differ: per-pixel
// disagreement <= 0.5 % of the image (328 px) and the covered fractions
// within 0.2 % of the image (both measured identical); the mesh must
// cover 2-60 % (a real render; the unit-box meshes at 2.2 cover ~6 %).
TEST_F(MeshRendererTest, CoverageMatchesEngineRasterizer) {
  for (const char* name : {"suzanne.obj", "horse.obj"}) {
    const TestMesh m = shared_mesh(name);
    renderer.upload_mesh(m.geometry);
    const Camera cam = oblique_camera();
    const std::vector<bool> ours = covered(draw(cam, on(kMagenta)), kMagenta);
    const std::vector<bool> engine = engine_coverage(m, cam);
    const double ours_fraction = static_cast<double>(count(ours)) / kPixels;
    const double engine_fraction = static_cast<double>(count(engine)) / kPixels;
    EXPECT_GT(ours_fraction, 0.02) << name;
    EXPECT_LT(ours_fraction, 0.60) << name;
    EXPECT_NEAR(ours_fraction, engine_fraction, 0.002) << name;
    EXPECT_LE(mismatches(ours, engine), static_cast<std::size_t>(0.005 * kPixels)) << name;
  }
}

// 2. Per-vertex colors: red where x > 0, blue where x < 0, seen from +z so
// world x = 0 is image column 128. Red-dominant pixels (r > 2b, r > 2g) lie
// right of column 120 and blue-dominant ones left of 136 (faces straddling
// x = 0 blend the two over a face width, measured up to 6 px), >= 99.5 %
// each; each hue >= 20 % of the covered pixels.
TEST_F(MeshRendererTest, VertexColorsShowInTheirImageHalves) {
  TestMesh m = shared_mesh("suzanne.obj");
  for (std::size_t i = 0; i < m.geometry.positions.size(); i += 3) {
    const bool right = m.geometry.positions[i] > 0.0f;
    m.geometry.colors.insert(m.geometry.colors.end(), {right ? 1.0f : 0.0f, 0.0f, right ? 0.0f : 1.0f});
  }
  renderer.upload_mesh(m.geometry);
  const Image img = draw(front_camera(), on(kMagenta));
  std::size_t covered_n = 0, red = 0, red_right = 0, blue = 0, blue_left = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (img.equals(x, y, kMagenta)) continue;
      ++covered_n;
      const glm::vec3 c = img.at(x, y);
      if (c.r > 2.0f * c.b && c.r > 2.0f * c.g) red++, red_right += x >= 120;
      if (c.b > 2.0f * c.r && c.b > 2.0f * c.g) blue++, blue_left += x < 136;
    }
  ASSERT_GT(covered_n, 0u);
  EXPECT_GE(red, covered_n / 5);
  EXPECT_GE(blue, covered_n / 5);
  EXPECT_GE(static_cast<double>(red_right), 0.995 * static_cast<double>(red));
  EXPECT_GE(static_cast<double>(blue_left), 0.995 * static_cast<double>(blue));
}

// Index of the nearest table entry (RGB distance): where on the map a pixel is.
int nearest_entry(const ColormapTable& table, glm::vec3 c) {
  int best = 0;
  float best_d = 1e9f;
  for (int i = 0; i < 256; ++i) {
    const glm::vec3 t(table[i][0], table[i][1], table[i][2]);
    const float d = glm::dot(t - c, t - c);
    if (d < best_d) best_d = d, best = i;
  }
  return best;
}

// 3. Heatmap of scalar = vertex y over [min y, max y], seen from +z (world
// y = 0 is image row 128). With viridis, pixels nearest the low quarter of
// the table (index < 64) lie below row 128 and those nearest the top quarter
// (> 191) above it, >= 95 % each, and each class holds >= 3 % of the covered
// pixels (the light shading dims by <= 25 %, which shifts the nearest entry
// by less than a quarter). With magma the mean covered color differs by more
// than 0.15 (sum of |dRGB|).
TEST_F(MeshRendererTest, HeatmapFollowsScalarAndColormap) {
  const TestMesh m = shared_mesh("suzanne.obj");
  renderer.upload_mesh(m.geometry);
  std::vector<float> y;
  for (std::size_t i = 1; i < m.geometry.positions.size(); i += 3) y.push_back(m.geometry.positions[i]);
  renderer.upload_scalar(y);
  DrawOptions o = on(kMagenta, Surface::Heatmap);
  o.heat_min = *std::min_element(y.begin(), y.end());
  o.heat_max = *std::max_element(y.begin(), y.end());

  auto mean_color = [&](const Image& img) {
    glm::dvec3 sum(0.0);
    std::size_t n = 0;
    for (int r = 0; r < kSize; ++r)
      for (int x = 0; x < kSize; ++x)
        if (!img.equals(x, r, kMagenta)) sum += glm::dvec3(img.at(x, r)), ++n;
    return n ? sum / static_cast<double>(n) : sum;
  };

  o.colormap = Colormap::Viridis;
  const Image viridis = draw(front_camera(), o);
  const ColormapTable& table = colormap_table(Colormap::Viridis);
  std::size_t covered_n = 0, low = 0, low_below = 0, high = 0, high_above = 0;
  for (int r = 0; r < kSize; ++r)
    for (int x = 0; x < kSize; ++x) {
      if (viridis.equals(x, r, kMagenta)) continue;
      ++covered_n;
      const int i = nearest_entry(table, viridis.at(x, r));
      if (i < 64) low++, low_below += r >= 128;
      if (i > 191) high++, high_above += r < 128;
    }
  ASSERT_GT(covered_n, 0u);
  EXPECT_GE(low, covered_n * 3 / 100);
  EXPECT_GE(high, covered_n * 3 / 100);
  EXPECT_GE(static_cast<double>(low_below), 0.95 * static_cast<double>(low));
  EXPECT_GE(static_cast<double>(high_above), 0.95 * static_cast<double>(high));

  o.colormap = Colormap::Magma;
  const Image magma = draw(front_camera(), o);
  const glm::dvec3 d = glm::abs(mean_color(viridis) - mean_color(magma));
  EXPECT_GT(d.x + d.y + d.z, 0.15);
}

// 4. Ten markers at spread-out vertices (some behind the surface: markers
// draw on top, depth test off, so users see them through the mesh). The
// marker color (pure green, alpha 1) is found within 2 px of the projected
// position of >= 9 of them, and nowhere in the image with markers off.
TEST_F(MeshRendererTest, MarkersDrawOnTopAtProjectedPositions) {
  const TestMesh m = shared_mesh("suzanne.obj");
  renderer.upload_mesh(m.geometry);
  const glm::vec3 green(0.0f, 1.0f, 0.0f);
  std::vector<Marker> markers;
  const std::size_t n = m.geometry.positions.size() / 3;
  for (std::size_t k = 0; k < 10; ++k) {
    const std::size_t v = (k * n) / 10 + n / 20;
    markers.push_back(
        {glm::vec3(m.geometry.positions[3 * v], m.geometry.positions[3 * v + 1], m.geometry.positions[3 * v + 2]),
         glm::vec4(green, 1.0f)});
  }
  renderer.upload_markers(markers);
  const Camera cam = oblique_camera();
  DrawOptions o = on(kMagenta, Surface::Grey);

  auto found_near = [&](const Image& img, glm::vec2 p) {
    const int cx = static_cast<int>(std::floor(p.x)), cy = static_cast<int>(std::floor(p.y));
    for (int y = std::max(cy - 2, 0); y <= std::min(cy + 2, kSize - 1); ++y)
      for (int x = std::max(cx - 2, 0); x <= std::min(cx + 2, kSize - 1); ++x)
        if (img.equals(x, y, green, 4.0f / 255.0f)) return true;
    return false;
  };
  auto green_pixels = [&](const Image& img) {
    std::size_t g = 0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) g += img.equals(x, y, green, 4.0f / 255.0f);
    return g;
  };

  const Image with = draw(cam, o);
  int hits = 0;
  for (const Marker& mk : markers) hits += found_near(with, project(cam, mk.position));
  EXPECT_GE(hits, 9);

  o.markers = false;
  const Image without = draw(cam, o);
  EXPECT_EQ(green_pixels(without), 0u);
  for (const Marker& mk : markers) EXPECT_FALSE(found_near(without, project(cam, mk.position)));
}

// 5. Wireframe (drawn in the face pass by wire.geom, antialiased): over the
// pixels the plain Grey render covers, the mean luminance with the wireframe
// is >= 0.1 lower (dark edges on every facet; measured 0.2 for suzanne at
// this size) and >= 5 % of them turn darker by > 0.1 (wire pixels). Outside
// the silhouette nothing changes at all: the wires live inside the faces.
TEST_F(MeshRendererTest, WireframeDarkensOnlyInsideTheSilhouette) {
  const TestMesh m = shared_mesh("suzanne.obj");
  renderer.upload_mesh(m.geometry);
  const Camera cam = oblique_camera();
  DrawOptions o = on(kMagenta, Surface::Grey);
  const Image plain = draw(cam, o);
  o.wireframe = true;
  const Image wired = draw(cam, o);
  const std::vector<bool> mask = covered(plain, kMagenta);

  double lum_plain = 0.0, lum_wired = 0.0;
  std::size_t n = 0, wire = 0, changed_outside = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (!mask[static_cast<std::size_t>(y) * kSize + x]) {
        changed_outside += !wired.equals(x, y, kMagenta, 0.0f);
        continue;
      }
      const float a = luminance(plain.at(x, y)), b = luminance(wired.at(x, y));
      lum_plain += a;
      lum_wired += b;
      ++n;
      wire += b < a - 0.1f;
    }
  ASSERT_GT(n, 0u);
  EXPECT_GE((lum_plain - lum_wired) / static_cast<double>(n), 0.1);
  EXPECT_GE(wire, n / 20);
  EXPECT_EQ(changed_outside, 0u);
}

// 5b. Wires alone (show_mesh = false): a depth pass hides the edges of the
// far side, so the wire-only image shows the same edges as the overlay on
// the faces: the pixels it changes and the pixels the overlay darkens (by
// any amount) differ in <= 10 % of the latter (a see-through wireframe
// would add the far side's edges), every changed pixel lies inside the
// silhouette, and >= 5 % of the silhouette carries a wire.
TEST_F(MeshRendererTest, WireframeAloneHidesTheFarSide) {
  renderer.upload_mesh(shared_mesh("suzanne.obj").geometry);
  const Camera cam = oblique_camera();
  DrawOptions o = on(kMagenta, Surface::Grey);
  const Image plain = draw(cam, o);
  o.wireframe = true;
  const Image overlay = draw(cam, o);
  o.show_mesh = false;
  const Image alone = draw(cam, o);
  const std::vector<bool> mask = covered(plain, kMagenta), wires = covered(alone, kMagenta);
  std::size_t outside = 0, darkened = 0, differ = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * kSize + x;
      outside += wires[i] && !mask[i];
      const bool dark = mask[i] && luminance(overlay.at(x, y)) < luminance(plain.at(x, y)) - 0.5f / 255.0f;
      darkened += dark;
      differ += dark != wires[i];
    }
  EXPECT_EQ(outside, 0u);
  EXPECT_GE(count(wires), count(mask) / 20);
  EXPECT_LE(differ, darkened / 10);
}

// 6. Ghost alone (show_mesh = false): an icosphere (closed; back faces culled,
// so one layer) in ghost_color with alpha a = 0.25. Every covered pixel must
// be bg (1 - a) + a * shade * ghost with shade in [0.8, 1] (the ghost's light
// shading), per channel within 2/255, i.e. blended, and every one must be
// > 0.3 (sum of |dRGB|) away from the opaque ghost color.
TEST_F(MeshRendererTest, GhostIsTranslucent) {
  const TestMesh sphere = from_mesh(make_icosphere(3));
  renderer.upload_ghost(sphere.geometry);
  DrawOptions o;
  o.show_mesh = false;
  o.ghost = true;
  const Image img = draw(oblique_camera(), o);
  const glm::vec3 g(o.ghost_color), bg = o.background;
  const float a = o.ghost_color.a;
  const glm::vec3 lo = bg * (1.0f - a) + a * 0.8f * g, hi = bg * (1.0f - a) + a * g;
  const float tol = 2.0f / 255.0f;
  std::size_t n = 0, blended = 0, opaque_like = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      if (img.equals(x, y, bg, 0.5f / 255.0f)) continue;
      ++n;
      const glm::vec3 c = img.at(x, y);
      blended += glm::all(glm::greaterThanEqual(c, lo - tol)) && glm::all(glm::lessThanEqual(c, hi + tol));
      const glm::vec3 d = glm::abs(c - g);
      opaque_like += d.x + d.y + d.z <= 0.3f;
    }
  EXPECT_GT(n, static_cast<std::size_t>(kPixels / 20));
  EXPECT_EQ(blended, n);
  EXPECT_EQ(opaque_like, 0u);
}

// 7. Re-uploads with changing counts (remeshing): horse (big), a small
// icosphere, then an empty mesh. Each draws without a GL error, the counts
// follow, the coverage matches the engine's for that mesh (disagreement <=
// 0.5 % of the image) and the empty mesh covers nothing.
TEST_F(MeshRendererTest, UploadsWithChangingCounts) {
  const Camera cam = oblique_camera();
  const TestMesh big = shared_mesh("horse.obj");
  const TestMesh small = scaled(from_mesh(make_icosphere(1)), 0.5f);
  std::size_t last_coverage = 0;
  for (const TestMesh* m : {&big, &small}) {
    renderer.upload_mesh(m->geometry);
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    EXPECT_EQ(renderer.vertex_count(), m->geometry.positions.size() / 3);
    EXPECT_EQ(renderer.face_count(), m->geometry.faces.size() / 3);
    const std::vector<bool> ours = covered(draw(cam, on(kMagenta)), kMagenta);
    EXPECT_LE(mismatches(ours, engine_coverage(*m, cam)), static_cast<std::size_t>(0.005 * kPixels));
    EXPECT_NE(count(ours), last_coverage);
    last_coverage = count(ours);
  }
  // A scalar of the wrong count is ignored (grey), not read past the buffer.
  renderer.upload_scalar(std::vector<float>(7, 1.0f));
  DrawOptions heat = on(kMagenta, Surface::Heatmap);
  EXPECT_GT(count(covered(draw(cam, heat), kMagenta)), 0u);

  renderer.upload_mesh(MeshGeometry{});
  renderer.upload_markers({});
  renderer.upload_ghost(MeshGeometry{});
  EXPECT_EQ(renderer.face_count(), 0u);
  DrawOptions all = on(kMagenta);
  all.wireframe = all.ghost = all.markers = true;
  EXPECT_EQ(count(covered(draw(cam, all), kMagenta)), 0u);
  EXPECT_THROW(renderer.upload_mesh(MeshGeometry{{0, 0, 0}, {}, {0, 0, 1}}), InputError);
}

// 9. Orientation: clear the frame dark, then draw (clear + mesh) into the top
// half's viewport only. read_rgb is top-down, so rows 0..127 hold the draw's
// background or mesh and rows 128..255 the dark clear, exactly; and the
// scissor kept the clear out of the bottom half.
TEST_F(MeshRendererTest, ReadRgbIsTopDown) {
  gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  renderer.upload_mesh(shared_mesh("suzanne.obj").geometry);
  renderer.draw(front_camera().view_projection(), {0, kSize / 2, kSize, kSize / 2}, on(kMagenta));
  const Image img{context.read_rgb()};
  std::size_t top_black = 0, top_magenta = 0, bottom_black = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const bool black = img.equals(x, y, glm::vec3(0.0f), 0.0f);
      if (y < kSize / 2)
        top_black += black, top_magenta += img.equals(x, y, kMagenta, 0.0f);
      else
        bottom_black += black;
    }
  EXPECT_EQ(top_black, 0u);
  EXPECT_GT(top_magenta, static_cast<std::size_t>(kPixels / 4));  // mostly background, some mesh
  EXPECT_LT(top_magenta, static_cast<std::size_t>(kPixels / 2));
  EXPECT_EQ(bottom_black, static_cast<std::size_t>(kPixels / 2));
  EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// 10. draw_cached gives draw()'s pixels, in an offset viewport: the first
// call draws directly (exactly equal), a repeat draws into the layer, further
// repeats only copy it; a new matrix, option or upload draws again. Mesa
// rasterizes a framebuffer object upside down from the window's, so a few
// edge pixels round differently: measured 8 channel values off by 1 of 98k,
// allowed <= 0.1 % of them off by <= 1.
bool nearly_equal(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size()) return false;
  std::size_t off = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const int d = std::abs(a[i] - b[i]);
    if (d > 1) return false;
    off += d;
  }
  return off <= a.size() / 1000;
}

TEST_F(MeshRendererTest, CachedDrawsEqualDirectOnesAndRedrawOnChange) {
  renderer.upload_mesh(shared_mesh("suzanne.obj").geometry);
  const Viewport half{0, kSize / 2, kSize, kSize / 2};
  auto frame = [&](const Camera& cam, const DrawOptions& o, bool cached) {
    gl.ClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    cached ? renderer.draw_cached(cam.view_projection(), half, o) : renderer.draw(cam.view_projection(), half, o);
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    return context.read_rgb();
  };
  DrawOptions o = on(kMagenta);
  o.wireframe = true;
  const auto direct = frame(front_camera(), o, false);
  EXPECT_EQ(frame(front_camera(), o, true), direct);
  EXPECT_EQ(renderer.cached_draws(), 1);
  for (std::int64_t draws : {2, 2, 2}) {
    EXPECT_TRUE(nearly_equal(frame(front_camera(), o, true), direct));
    EXPECT_EQ(renderer.cached_draws(), draws);
  }
  const auto turned = frame(oblique_camera(), o, false);
  EXPECT_NE(turned, direct);
  EXPECT_EQ(frame(oblique_camera(), o, true), turned);  // new: drawn directly
  EXPECT_EQ(renderer.cached_draws(), 3);
  o.wireframe = false;
  frame(oblique_camera(), o, true);
  EXPECT_EQ(renderer.cached_draws(), 4);
  renderer.upload_markers({{glm::vec3(0.0f), glm::vec4(1.0f)}});
  frame(oblique_camera(), o, true);
  EXPECT_EQ(renderer.cached_draws(), 5);
}

// Faces in reverse order of their corners: the same surface, seen inside out.
MeshGeometry reversed(MeshGeometry g) {
  for (std::size_t f = 0; f + 2 < g.faces.size(); f += 3) std::swap(g.faces[f + 1], g.faces[f + 2]);
  return g;
}

// Mirrored in x: the same faces, now clockwise from outside.
MeshGeometry mirrored(MeshGeometry g) {
  for (std::size_t i = 0; i < g.positions.size(); i += 3) g.positions[i] = -g.positions[i];
  return g;
}

TEST(Closedness, ClosedOrientedMeshesOnly) {
  const MeshGeometry horse = shared_mesh("horse.obj").geometry;
  EXPECT_EQ(closedness(horse), Closedness::Outward);
  EXPECT_EQ(closedness(reversed(horse)), Closedness::Inward);
  EXPECT_EQ(closedness(mirrored(horse)), Closedness::Inward);
  EXPECT_EQ(closedness(shared_mesh("suzanne.obj").geometry), Closedness::Open);
  MeshGeometry holed = horse;
  holed.faces.resize(holed.faces.size() - 3);
  EXPECT_EQ(closedness(holed), Closedness::Open) << "a boundary";
  MeshGeometry flipped = horse;
  std::swap(flipped.faces[1], flipped.faces[2]);
  EXPECT_EQ(closedness(flipped), Closedness::Open) << "one face against its neighbours";
  EXPECT_EQ(closedness(MeshGeometry{}), Closedness::Open);
}

// Culling the hidden side of a closed mesh changes no pixel but depth ties:
// the horse, mirrored (the same faces as the upload before, now inward) and
// inside out (the front side culled then), from three sides, in each opaque
// mode and with wires. Open meshes, the camera inside the mesh's box and wires
// alone (whose far side shows) are drawn whole.
TEST_F(MeshRendererTest, CullingAClosedMeshChangesNoPixel) {
  const MeshGeometry horse = shared_mesh("horse.obj").geometry;
  std::vector<float> heights;
  for (std::size_t i = 1; i < horse.positions.size(); i += 3) heights.push_back(horse.positions[i]);
  const MeshGeometry meshes[] = {horse, mirrored(horse), reversed(horse)};
  for (const MeshGeometry& mesh : meshes) {
    renderer.upload_mesh(mesh);
    renderer.upload_scalar(heights);
    for (const Camera& cam : {front_camera(), oblique_camera(), camera_from({0.2f, -1.0f, 0.3f})}) {
      for (int variant = 0; variant < 4; ++variant) {
        DrawOptions o = on(kMagenta, variant == 1 ? Surface::Grey : variant == 2 ? Surface::Heatmap : Surface::Colors);
        o.wireframe = variant == 3;
        o.cull_closed = false;
        const Image whole = draw(cam, o);
        EXPECT_FALSE(renderer.culled_last_draw());
        o.cull_closed = true;
        const Image culled = draw(cam, o);
        EXPECT_TRUE(renderer.culled_last_draw()) << variant;
        EXPECT_GT(count(covered(culled, kMagenta)), kPixels / 50u);
        // A back and a front fragment at equal depth on the silhouette: the
        // unculled draw keeps the first drawn (seen once: 1 pixel, 1-3 values).
        std::size_t off = 0;
        for (std::size_t i = 0; i < whole.rgb.size(); ++i) off += culled.rgb[i] != whole.rgb[i];
        EXPECT_LE(off, 9u) << "variant " << variant << " mesh " << &mesh - &meshes[0];
      }
    }
  }
  DrawOptions wires_alone = on(kMagenta);
  wires_alone.show_mesh = false;
  wires_alone.wireframe = true;
  draw(oblique_camera(), wires_alone);
  EXPECT_FALSE(renderer.culled_last_draw()) << "wires alone";
  draw(camera_from({0.0f, 0.0f, 1.0f}, 0.05f), on(kMagenta));
  EXPECT_FALSE(renderer.culled_last_draw()) << "the camera inside the box";
  renderer.upload_mesh(shared_mesh("suzanne.obj").geometry);
  draw(oblique_camera(), on(kMagenta));
  EXPECT_FALSE(renderer.culled_last_draw()) << "an open mesh";
}

// Writes 512 x 512 renders to <build>/tests/viewer/renders/ for a person to look
// at (checked here only for GL errors): lit colors, grey + wireframe, two
// heatmaps, markers, the ghost.
TEST(MeshRendererPngs, WritesReferenceRenders) {
  OffscreenContext context(512, 512);
  const GlApi& gl = context.gl();
  MeshRenderer renderer(gl);
  auto draw = [&](const Camera& cam, const DrawOptions& options) {
    renderer.draw(cam.view_projection(), {0, 0, 512, 512}, options);
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    return Image{context.read_rgb(), 512, 512};
  };
  TestMesh m = shared_mesh("suzanne.obj");
  for (std::size_t i = 0; i < m.geometry.positions.size(); i += 3) {
    const glm::vec3 p(m.geometry.positions[i], m.geometry.positions[i + 1], m.geometry.positions[i + 2]);
    const glm::vec3 c = glm::clamp(p + 0.5f, 0.0f, 1.0f);
    m.geometry.colors.insert(m.geometry.colors.end(), {0.3f + 0.7f * c.x, 0.3f + 0.7f * c.y, 0.3f + 0.7f * c.z});
  }
  renderer.upload_mesh(m.geometry);
  std::vector<float> y;
  for (std::size_t i = 1; i < m.geometry.positions.size(); i += 3) y.push_back(m.geometry.positions[i]);
  renderer.upload_scalar(y);
  std::vector<Marker> markers;
  for (std::size_t v = 0; v < m.geometry.positions.size() / 3; v += 37)
    markers.push_back(
        {glm::vec3(m.geometry.positions[3 * v], m.geometry.positions[3 * v + 1], m.geometry.positions[3 * v + 2]),
         glm::vec4(1.0f, 0.55f, 0.1f, v % 2 ? 1.0f : 0.5f)});
  renderer.upload_markers(markers);
  renderer.upload_ghost(scaled(m, 1.08f).geometry);
  const Camera cam = camera_from({0.45f, 0.3f, 1.0f}, 1.4f);

  DrawOptions o;
  o.markers = false;
  write_png("colors.png", draw(cam, o));
  o.surface = Surface::Grey;
  o.wireframe = true;
  write_png("grey_wireframe.png", draw(cam, o));
  o.show_mesh = false;
  write_png("wireframe_alone.png", draw(cam, o));
  o.show_mesh = true;
  o.wireframe = false;
  o.surface = Surface::Heatmap;
  o.heat_min = -0.5f;
  o.heat_max = 0.5f;
  write_png("heatmap_viridis.png", draw(cam, o));
  o.colormap = Colormap::Coolwarm;
  write_png("heatmap_coolwarm.png", draw(cam, o));
  o.surface = Surface::Colors;
  o.markers = true;
  write_png("markers.png", draw(cam, o));
  o.markers = false;
  o.ghost = true;
  write_png("ghost.png", draw(cam, o));
}

// 8. ImGuiRenderer: a window at (20,20) 200 x 150 with text and a green
// button over a cleared frame. Pixels of an empty patch of the window equal
// WindowBg alpha-blended over the clear color (within 2/255); text pixels
// (luminance > bg + 0.3) exist in the text line; the button shows its color
// (>= 200 px); an ImGui::Image of an uploaded texture (top half red, bottom
// half blue) shows red above blue; re-uploading the same size keeps the id.
class ImGuiRendererTest : public ::testing::Test {
 protected:
  OffscreenContext context{kSize, kSize};
  const GlApi& gl = context.gl();
};

TEST_F(ImGuiRendererTest, DrawsWindowTextButtonAndImage) {
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(kSize, kSize);
  io.DeltaTime = 1.0f / 60.0f;
  ImGui::StyleColorsDark();
  {
    ImGuiRenderer imgui(gl);
    std::vector<std::uint8_t> tex(16 * 16 * 3);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        std::uint8_t* p = &tex[static_cast<std::size_t>(y * 16 + x) * 3];
        p[0] = y < 8 ? 220 : 20, p[1] = 30, p[2] = y < 8 ? 20 : 220;
      }
    ImTextureID image = imgui.upload_rgb_texture(nullptr, 16, 16, tex.data());
    EXPECT_EQ(imgui.upload_rgb_texture(image, 16, 16, tex.data()), image);  // same size: in place

    const ImVec4 button(0.1f, 0.8f, 0.2f, 1.0f);
    for (int frame = 0; frame < 2; ++frame) {  // the second frame has settled layout
      ImGui::NewFrame();
      ImGui::SetNextWindowPos(ImVec2(20, 20));
      ImGui::SetNextWindowSize(ImVec2(200, 150));
      ImGui::Begin("panel", nullptr, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize);
      ImGui::Text("Hello TextR3Mesh");
      ImGui::PushStyleColor(ImGuiCol_Button, button);
      ImGui::Button("Remesh", ImVec2(80, 24));
      ImGui::PopStyleColor();
      ImGui::Image(image, ImVec2(32, 32));
      ImGui::End();
      ImGui::Render();
    }
    const glm::vec3 clear(0.5f, 0.25f, 0.2f);
    gl.Viewport(0, 0, kSize, kSize);
    gl.ClearColor(clear.r, clear.g, clear.b, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    imgui.render(ImGui::GetDrawData());
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    const Image img{context.read_rgb()};
    write_png("imgui.png", img);

    const ImVec4 wb = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    const glm::vec3 window = glm::vec3(wb.x, wb.y, wb.z) * wb.w + clear * (1.0f - wb.w);
    std::size_t patch = 0, patch_ok = 0;
    for (int y = 140; y < 160; ++y)  // right of the widgets, below the text
      for (int x = 150; x < 210; ++x) ++patch, patch_ok += img.equals(x, y, window, 2.0f / 255.0f);
    EXPECT_EQ(patch_ok, patch);
    EXPECT_TRUE(img.equals(10, 10, clear, 1.0f / 255.0f));  // outside the window

    std::size_t text = 0;
    for (int y = 24; y < 44; ++y)
      for (int x = 24; x < 216; ++x) text += luminance(img.at(x, y)) > luminance(window) + 0.3f;
    EXPECT_GT(text, 30u);

    std::size_t button_px = 0, red_top = 0, blue_bottom = 0;
    for (int y = 20; y < 170; ++y)
      for (int x = 20; x < 220; ++x) {
        button_px += img.equals(x, y, glm::vec3(button.x, button.y, button.z), 2.0f / 255.0f);
        const glm::vec3 c = img.at(x, y);
        if (c.r > 0.8f && c.b < 0.15f && c.g < 0.2f) red_top += y;  // sums of rows, compared below
        if (c.b > 0.8f && c.r < 0.15f && c.g < 0.2f) blue_bottom += y;
      }
    EXPECT_GE(button_px, 200u);
    std::size_t red_n = 0, blue_n = 0;
    for (int y = 20; y < 170; ++y)
      for (int x = 20; x < 220; ++x) {
        const glm::vec3 c = img.at(x, y);
        red_n += c.r > 0.8f && c.b < 0.15f && c.g < 0.2f;
        blue_n += c.b > 0.8f && c.r < 0.15f && c.g < 0.2f;
      }
    ASSERT_GE(red_n, 200u);  // 32 x 16 px each, minus the linear-filtered seam
    ASSERT_GE(blue_n, 200u);
    EXPECT_LT(static_cast<double>(red_top) / red_n, static_cast<double>(blue_bottom) / blue_n);
    imgui.delete_texture(image);
  }
  ImGui::DestroyContext();
}

void count_callback(const ImDrawList*, const ImDrawCmd* cmd) { ++*static_cast<int*>(cmd->UserCallbackData); }

// 8b. FramebufferScale 2 (DisplaySize 128 points on the 256 px frame): the
// window at (10,10) 100 x 75 points covers pixels (20,20)-(220,170), so the
// same patch as above holds WindowBg and (10,10) the clear color. A draw
// list of > 64k vertices (3000 antialiased circles) makes ImGui use
// VtxOffset: the last circle, in its own color, shows at its position
// (>= 30 px of it within its radius). A user callback runs once, and
// ImDrawCallback_ResetRenderState keeps the drawing after it intact.
TEST_F(ImGuiRendererTest, FramebufferScaleVtxOffsetAndCallbacks) {
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(kSize / 2, kSize / 2);
  io.DisplayFramebufferScale = ImVec2(2.0f, 2.0f);
  io.DeltaTime = 1.0f / 60.0f;
  ImGui::StyleColorsDark();
  {
    ImGuiRenderer imgui(gl);
    int calls = 0;
    const ImU32 grey = IM_COL32(90, 90, 90, 255), orange = IM_COL32(255, 128, 0, 255);
    for (int frame = 0; frame < 2; ++frame) {
      ImGui::NewFrame();
      ImGui::SetNextWindowPos(ImVec2(10, 10));
      ImGui::SetNextWindowSize(ImVec2(100, 75));
      ImGui::Begin("scaled", nullptr, ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize);
      ImGui::End();
      ImDrawList* bg = ImGui::GetBackgroundDrawList();
      for (int i = 0; i < 3000; ++i) bg->AddCircleFilled(ImVec2(115, 100), 4.0f, grey, 32);
      bg->AddCallback(count_callback, &calls);
      bg->AddCallback(ImDrawCallback_ResetRenderState, nullptr);
      bg->AddCircleFilled(ImVec2(118, 118), 6.0f, orange, 32);
      ImGui::Render();
    }
    ASSERT_GT(ImGui::GetDrawData()->TotalVtxCount, 65536);
    const glm::vec3 clear(0.5f, 0.25f, 0.2f);
    gl.Viewport(0, 0, kSize, kSize);
    gl.ClearColor(clear.r, clear.g, clear.b, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    calls = 0;
    imgui.render(ImGui::GetDrawData());
    EXPECT_EQ(gl.GetError(), static_cast<GLenum>(GL_NO_ERROR));
    EXPECT_EQ(calls, 1);
    const Image img{context.read_rgb()};
    write_png("imgui_scaled.png", img);

    const ImVec4 wb = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
    const glm::vec3 window = glm::vec3(wb.x, wb.y, wb.z) * wb.w + clear * (1.0f - wb.w);
    std::size_t patch = 0, patch_ok = 0;
    for (int y = 140; y < 160; ++y)
      for (int x = 150; x < 210; ++x) ++patch, patch_ok += img.equals(x, y, window, 2.0f / 255.0f);
    EXPECT_EQ(patch_ok, patch);
    EXPECT_TRUE(img.equals(10, 10, clear, 1.0f / 255.0f));
    EXPECT_TRUE(img.equals(230, 30, clear, 1.0f / 255.0f));  // right of the window

    std::size_t last = 0;  // the orange circle: center (236,236) px, radius 12 px
    for (int y = 224; y < 248; ++y)
      for (int x = 224; x < 248; ++x) last += img.equals(x, y, glm::vec3(1.0f, 128.0f / 255.0f, 0.0f), 2.0f / 255.0f);
    EXPECT_GE(last, 30u);
  }
  ImGui::DestroyContext();
}

TEST(ShaderSources, EmbedsEveryShaderAndRejectsUnknownNames) {
  for (const char* name :
       {"surface.vert", "surface.frag", "wire.geom", "marker.vert", "marker.frag", "imgui.vert", "imgui.frag"})
    EXPECT_EQ(shader_source(name).rfind("#version 330 core", 0), 0u) << name;
  EXPECT_THROW(shader_source("missing.frag"), GlError);
}

TEST(Colormaps, EndsAndInterpolation) {
  // Published end colors: viridis #440154 -> #fde725, magma #000004 -> #fcfdbf.
  EXPECT_NEAR(colormap_table(Colormap::Viridis)[0][0], 0x44 / 255.0f, 1e-6f);
  EXPECT_NEAR(colormap_table(Colormap::Viridis)[255][1], 0xe7 / 255.0f, 1e-6f);
  EXPECT_NEAR(colormap_table(Colormap::Magma)[255][2], 0xbf / 255.0f, 1e-6f);
  // Coolwarm is blue at the low end, red at the high end, grey in the middle.
  const auto lo = colormap_color(Colormap::Coolwarm, 0.0f), hi = colormap_color(Colormap::Coolwarm, 1.0f);
  const auto mid = colormap_color(Colormap::Coolwarm, 0.5f);
  EXPECT_GT(lo[2], lo[0]);
  EXPECT_GT(hi[0], hi[2]);
  EXPECT_NEAR(mid[0], mid[2], 0.02f);
  // Clamped outside [0,1]; halfway between two entries is their mean.
  EXPECT_EQ(colormap_color(Colormap::Magma, -3.0f), colormap_color(Colormap::Magma, 0.0f));
  const auto& t = colormap_table(Colormap::Viridis);
  EXPECT_NEAR(colormap_color(Colormap::Viridis, 10.5f / 255.0f)[1], 0.5f * (t[10][1] + t[11][1]), 1e-5f);
}

}  // namespace
}  // namespace r3m::viewer
