// Issue 16 item 12 through the frame loop on an OSMesa context, with mouse
// and keys fed to ImGui's io: picking (a CPU ray cast, checked against a
// screen-space reference), the split view and the file browser.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "../common/temp_dir.h"
#include "actions.h"
#include "frame_harness.h"
#include "gl/offscreen_context.h"
#include "viewer.h"

namespace r3m::viewer {
namespace {

const std::string kMeshDir = std::string(R3M_SHARED_DATA) + "/meshes/";

// Two squares facing +x: a small one in front (x = 1) of a large one (x = 0).
constexpr const char* kTwoSquares =
    "v 0 -1 -1\nv 0 1 -1\nv 0 1 1\nv 0 -1 1\n"
    "v 1 -0.5 -0.5\nv 1 0.5 -0.5\nv 1 0.5 0.5\nv 1 -0.5 0.5\n"
    "f 1 2 3\nf 1 3 4\nf 5 6 7\nf 5 7 8\n";

class ViewerTools : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1024, kHeight = 640;
  ViewerTools() : context_(kWidth, kHeight), imgui_(kWidth, kHeight), state_(AppOptions{dir_.path(), false, false}) {}

  void frame_at(glm::vec2 point, bool down) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(point.x, point.y);
    io.MouseDown[0] = down;
    viewer_->frame(kWidth, kHeight);
  }
  // Press and release without moving: a click.
  void click(glm::vec2 point) {
    frame_at(point, false);
    frame_at(point, true);
    frame_at(point, false);
  }
  void press(int key) {
    ImGuiIO& io = ImGui::GetIO();
    io.KeysDown[key] = true;
    viewer_->frame(kWidth, kHeight);
    io.KeysDown[key] = false;
    viewer_->frame(kWidth, kHeight);
  }
  // Where a unit-box point of the mesh appears in viewport i (window pixels = points here).
  glm::vec2 screen_of(glm::vec3 world, std::size_t i = 0) const {
    const auto p = window_pixel(state_.camera.view_projection(viewer_->aspect(i)), viewer_->viewports()[i], kHeight,
                                world);
    return p.value_or(glm::vec2(-1.0f));
  }
  void open(const std::string& path) {
    ASSERT_TRUE(open_mesh(state_, path)) << state_.banner_error;
    viewer_ = std::make_unique<Viewer>(context_.gl(), state_);
    frame_at({1, 1}, false);
  }

  testing::TempDir dir_;
  OffscreenContext context_;
  ImGuiScope imgui_;
  AppState state_;
  std::unique_ptr<Viewer> viewer_;
};

glm::vec3 vertex_at(const at::Tensor& t, std::int64_t i) {
  return {t[i][0].item<float>(), t[i][1].item<float>(), t[i][2].item<float>()};
}

// The reference pick in screen space: the faces whose projected triangle
// holds the pixel (well inside, not on an edge), nearest by interpolated depth.
// -1: none; -2: the pixel is too near an edge to say.
std::int64_t screen_space_face(const Snapshot& snap, const glm::mat4& vp, glm::vec2 ndc) {
  std::int64_t best = -1;
  float best_depth = std::numeric_limits<float>::max();
  for (std::int64_t f = 0; f < snap.faces.size(0); ++f) {
    glm::vec3 c[3];
    for (int k = 0; k < 3; ++k) {
      const glm::vec4 clip = vp * glm::vec4(vertex_at(snap.vertices, snap.faces[f][k].item<std::int64_t>()), 1.0f);
      c[k] = glm::vec3(clip) / clip.w;
    }
    const glm::vec2 e1 = glm::vec2(c[1] - c[0]), e2 = glm::vec2(c[2] - c[0]), d = ndc - glm::vec2(c[0]);
    const float det = e1.x * e2.y - e1.y * e2.x;
    if (std::abs(det) < 1e-12f) continue;
    const float u = (d.x * e2.y - d.y * e2.x) / det, v = (e1.x * d.y - e1.y * d.x) / det;
    const float inside = std::min({u, v, 1 - u - v});
    if (inside < -0.02f) continue;
    if (inside < 0.02f) return -2;
    const float depth = (1 - u - v) * c[0].z + u * c[1].z + v * c[2].z;
    if (depth < best_depth) {
      best_depth = depth;
      best = f;
    }
  }
  return best;
}

TEST_F(ViewerTools, AClickPicksTheFrontFaceAndItsNearestVertexWithItsValues) {
  open(dir_.write("squares.obj", kTwoSquares).string());
  state_.camera.look_from(0, 0);  // from +x: the small square in front
  frame_at({1, 1}, false);
  const auto snap = state_.current_snapshot();
  ASSERT_EQ(snap->faces.size(0), 4);
  // The corner of the small square at (1, 0.5, 0.5) in the input, clicked a few pixels inside it.
  std::int64_t corner = -1;
  float front = -1e9f;
  for (std::int64_t i = 0; i < snap->vertices.size(0); ++i) front = std::max(front, vertex_at(snap->vertices, i).x);
  for (std::int64_t i = 0; i < snap->vertices.size(0); ++i) {
    const glm::vec3 p = vertex_at(snap->vertices, i);
    if (p.x == front && p.y > 0 && p.z > 0) corner = i;
  }
  ASSERT_GE(corner, 0);
  const glm::vec2 at = screen_of(vertex_at(snap->vertices, corner)), center = screen_of({front, 0, 0});
  click(at + 4.0f * glm::normalize(center - at));
  ASSERT_TRUE(viewer_->picked());
  const PickResult& p = *viewer_->picked();
  EXPECT_FALSE(p.input);
  EXPECT_EQ(p.vertex, corner);
  EXPECT_EQ(p.vertex_id, snap->ids[corner].item<std::int64_t>());
  EXPECT_NEAR(p.hit.x, front, 1e-4f) << "the front square, not the one behind";
  for (const std::int64_t c : p.corners) EXPECT_EQ(vertex_at(snap->vertices, c).x, front);
  const std::vector<float> ratio = heat_values(*snap, HeatQuantity::Ratio);
  EXPECT_EQ(p.heat[static_cast<int>(HeatQuantity::Ratio)], ratio[static_cast<std::size_t>(corner)]);
  EXPECT_TRUE(std::isnan(p.heat[static_cast<int>(HeatQuantity::TargetLength)])) << "the input has no sizing yet";

  // Beside the small square: the large one behind; beside both: nothing.
  const float back = snap->vertices.select(1, 0).min().item<float>(), edge = snap->vertices.max().item<float>();
  click(screen_of({back, 0.9f * edge, 0.9f * edge}));
  ASSERT_TRUE(viewer_->picked());
  EXPECT_LT(viewer_->picked()->hit.x, front - 0.1f);
  const Viewport& vp = viewer_->viewports()[0];
  click({static_cast<float>(vp.x + vp.width) - 5, kHeight - 5.0f});  // bottom right: the pick panel is bottom left
  EXPECT_FALSE(viewer_->picked()) << "a click beside the mesh clears the pick";
}

TEST_F(ViewerTools, PickedFacesEqualAScreenSpaceReferenceOnSuzanne) {
  open(kMeshDir + "suzanne.obj");
  state_.camera.look_from(30, 20);
  frame_at({1, 1}, false);
  const auto snap = state_.current_snapshot();
  const Viewport& vp = viewer_->viewports()[0];
  const glm::mat4 view_projection = state_.camera.view_projection(viewer_->aspect(0));
  int compared = 0, hits = 0;
  for (int gy = 1; gy < 12; ++gy) {
    for (int gx = 1; gx < 12; ++gx) {
      const glm::vec2 point(vp.x + vp.width * gx / 12.0f, 100 + (kHeight - 200) * gy / 12.0f);
      const auto ndc = viewport_ndc(vp, kHeight, point);
      ASSERT_TRUE(ndc);
      const std::int64_t expected = screen_space_face(*snap, view_projection, *ndc);
      if (expected == -2) continue;
      viewer_->pick_at(ImVec2(point.x, point.y));
      EXPECT_EQ(viewer_->picked() ? viewer_->picked()->face : -1, expected) << "at " << point.x << ", " << point.y;
      ++compared;
      hits += expected >= 0;
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(hits, 15) << "suzanne covers part of the grid";
}

// A drag orbits and does not pick; Esc clears; the mark is drawn.
TEST_F(ViewerTools, ADragOrbitsWithoutPickingAndTheMarkIsDrawnUntilEsc) {
  open(kMeshDir + "suzanne.obj");
  const Viewport vp = viewer_->viewports()[0];
  const glm::vec2 center(vp.x + vp.width / 2.0f, kHeight / 2.0f);
  const float azimuth = state_.camera.azimuth;
  frame_at(center, true);
  frame_at(center + glm::vec2(30, 0), true);
  frame_at(center + glm::vec2(30, 0), false);
  EXPECT_NE(state_.camera.azimuth, azimuth);
  EXPECT_FALSE(viewer_->picked()) << "a drag is not a click";
  click(center);
  ASSERT_TRUE(viewer_->picked()) << "suzanne's nose is at the center";
  const glm::vec2 mark = screen_of(viewer_->picked()->position);
  frame_at({1, 1}, false);
  auto yellow_near_mark = [&] {
    const std::vector<std::uint8_t> rgb = context_.read_rgb();
    int n = 0;
    for (int y = static_cast<int>(mark.y) - 9; y <= static_cast<int>(mark.y) + 9; ++y) {
      for (int x = static_cast<int>(mark.x) - 9; x <= static_cast<int>(mark.x) + 9; ++x) {
        const std::uint8_t* px = &rgb[(static_cast<std::size_t>(y) * kWidth + x) * 3];
        n += px[0] > 200 && px[1] > 170 && px[2] < 110;
      }
    }
    return n;
  };
  EXPECT_GT(yellow_near_mark(), 10) << "the ring around the picked vertex";
  press(256);  // Esc (GLFW key code)
  EXPECT_FALSE(viewer_->picked());
  EXPECT_EQ(yellow_near_mark(), 0);
}

// Split view: two equal viewports drawn with one camera show the same input
// alike before a run; a drag in either half turns both; a pick on the left is on the input.
TEST_F(ViewerTools, SplitViewDrawsInputAndOutputWithOneCamera) {
  open(kMeshDir + "suzanne.obj");
  press('S');
  ASSERT_TRUE(state_.display.split);
  ASSERT_EQ(viewer_->viewports().size(), 2u);
  const Viewport left = viewer_->viewports()[0], right = viewer_->viewports()[1];
  EXPECT_EQ(left.width, right.width);
  EXPECT_GT(right.x, left.x + left.width - 1);
  // Pixels that differ between the halves, and left-half pixels unlike its corner (the mesh), below the
  // status overlay and the labels under it (the banner wraps in a narrow viewport).
  auto halves_differ = [&](const std::vector<std::uint8_t>& rgb) {
    const std::uint8_t* corner = &rgb[(200 * static_cast<std::size_t>(kWidth) + left.x + 2) * 3];
    int differ = 0, covered = 0;
    for (int y = 200; y < kHeight - 60; ++y) {
      for (int x = 0; x < left.width; ++x) {
        const std::uint8_t* a = &rgb[(static_cast<std::size_t>(y) * kWidth + left.x + x) * 3];
        const std::uint8_t* b = &rgb[(static_cast<std::size_t>(y) * kWidth + right.x + x) * 3];
        differ += std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 6;
        covered += std::abs(a[0] - corner[0]) + std::abs(a[1] - corner[1]) + std::abs(a[2] - corner[2]) > 6;
      }
    }
    return std::pair{differ, covered};
  };
  const std::vector<std::uint8_t> before = context_.read_rgb();
  const auto [differ, covered] = halves_differ(before);
  EXPECT_GT(covered, 2000) << "the mesh is drawn in the left half";
  EXPECT_LT(differ, 20) << "the same mesh through the same camera on both sides";
  const glm::vec2 center(left.x + left.width / 2.0f, kHeight / 2.0f);
  frame_at(center, true);
  frame_at(center + glm::vec2(40, 10), true);
  frame_at(center + glm::vec2(40, 10), false);
  frame_at({1, 1}, false);
  const std::vector<std::uint8_t> turned = context_.read_rgb();
  EXPECT_LT(halves_differ(turned).first, 20) << "both sides turned together";
  int moved = 0;
  for (std::size_t i = 0; i < before.size(); i += 3) moved += before[i] != turned[i];
  EXPECT_GT(moved, 1000) << "the drag turned the view";
  click(center);
  ASSERT_TRUE(viewer_->picked());
  EXPECT_TRUE(viewer_->picked()->input);
  press('S');
  EXPECT_EQ(viewer_->viewports().size(), 1u);
  EXPECT_FALSE(viewer_->picked()) << "a pick on the input goes with its side";
}

// A folder of meshes and other files, as a user's might be.
void make_folder(const testing::TempDir& dir) {
  std::filesystem::create_directories(dir / "sub");
  std::filesystem::create_directories(dir / ".git");
  std::filesystem::copy_file(kMeshDir + "suzanne.obj", dir / "monkey.obj");
  for (const char* name : {"B.PLY", "c.off", "d.stl", "notes.txt", ".hidden.obj", "shot.png"}) dir.write(name, "x");
}

std::vector<BrowserEntry> entries(std::initializer_list<const char*> folders,
                                  std::initializer_list<const char*> files) {
  std::vector<BrowserEntry> out;
  for (const char* f : folders) out.push_back({f, true});
  for (const char* f : files) out.push_back({f, false});
  return out;
}

TEST(FileBrowserListing, FoldersThenMatchingFilesAndOneLineForABadFolderOrPath) {
  testing::TempDir dir;
  make_folder(dir);
  std::string error;
  EXPECT_EQ(list_folder(dir.path(), {".obj", ".ply", ".off", ".stl"}, &error),
            entries({"sub"}, {"B.PLY", "c.off", "d.stl", "monkey.obj"}));
  EXPECT_TRUE(error.empty()) << error;
  EXPECT_EQ(list_folder(dir.path(), {".png"}, &error), entries({"sub"}, {"shot.png"}));
  EXPECT_TRUE(list_folder(dir / "missing", {}, &error).empty());
  EXPECT_NE(error.find("cannot list"), std::string::npos) << error;
  FileBrowser browser;
  browser.open(dir / "monkey.obj");
  EXPECT_EQ(browser.folder(), dir.path()) << "a file's folder";
  EXPECT_FALSE(browser.submit("nothing-here.obj"));
  EXPECT_EQ(browser.error(), "no such file or folder: " + (dir / "nothing-here.obj").string());
  EXPECT_EQ(browser.entries().size(), 5u) << "the listing stays";
  browser.enter(dir / "missing");
  EXPECT_EQ(browser.folder(), dir.path());
  EXPECT_FALSE(browser.error().empty());
}

// Ctrl+O, the arrows and Enter through ImGui's io as the GLFW backend sends them.
TEST_F(ViewerTools, TheFileBrowserListsMeshesAndOpensTheSelectedOneWithEnter) {
  testing::TempDir folder;
  make_folder(folder);
  open(kMeshDir + "suzanne.obj");
  ImGuiIO& io = ImGui::GetIO();
  constexpr int kEnter = 257, kBackspace = 259, kDown = 264;  // GLFW key codes
  io.KeyMap[ImGuiKey_Enter] = kEnter;
  io.KeyMap[ImGuiKey_Backspace] = kBackspace;
  io.KeyMap[ImGuiKey_DownArrow] = kDown;
  io.KeyMap[ImGuiKey_UpArrow] = 265;
  io.KeyMap[ImGuiKey_Escape] = 256;
  io.KeyMap[ImGuiKey_A] = 'A';
  state_.mesh_path_input = (folder / "sub").string();
  io.KeyCtrl = true;
  press('O');
  io.KeyCtrl = false;
  const FileBrowser& browser = viewer_->file_browser();
  ASSERT_TRUE(browser.is_open());
  EXPECT_EQ(browser.folder(), folder / "sub") << "starts at the typed path";
  press(kBackspace);
  EXPECT_EQ(browser.folder(), folder.path()) << "Backspace: up";
  EXPECT_EQ(browser.entries(), entries({"sub"}, {"B.PLY", "c.off", "d.stl", "monkey.obj"}));

  // A typed relative path: Ctrl+A, "sub", Enter enters it; Backspace goes back up.
  const ImVec2 field = browser.path_field_center();
  click({field.x, field.y});
  io.KeyCtrl = true;
  press('A');
  io.KeyCtrl = false;
  for (const char c : std::string("sub")) {
    io.AddInputCharacter(static_cast<unsigned int>(c));
    viewer_->frame(kWidth, kHeight);
  }
  press(kEnter);
  EXPECT_EQ(browser.folder(), folder / "sub") << browser.error();
  EXPECT_TRUE(browser.is_open());
  press(kBackspace);
  ASSERT_EQ(browser.folder(), folder.path());

  // Down x5 ends on monkey.obj (the last entry); Enter opens it.
  for (int i = 0; i < 5; ++i) press(kDown);
  EXPECT_EQ(browser.selected(), 4);
  press(kEnter);
  viewer_->frame(kWidth, kHeight);
  EXPECT_FALSE(browser.is_open());
  ASSERT_TRUE(state_.document);
  EXPECT_EQ(std::filesystem::path(state_.document->path), folder / "monkey.obj") << state_.banner_error;
  EXPECT_EQ(state_.mesh_path_input, (folder / "monkey.obj").string());

  // The Target field's browser: a click selects, Enter fills the field (no mesh opened).
  state_.pending_browse = BrowseFor::Target;
  viewer_->frame(kWidth, kHeight);
  ASSERT_TRUE(browser.is_open());
  const ImVec2 ply = browser.entry_center(1);
  click({ply.x, ply.y});
  EXPECT_EQ(browser.selected(), 1);
  press(kEnter);
  EXPECT_EQ(state_.prompt.target, (folder / "B.PLY").string());
  EXPECT_EQ(std::filesystem::path(state_.document->path), folder / "monkey.obj");
}

// Issue 16 item 10 at 1024 x 640: the columns default to 307 points each (a
// 410-point viewport); [ and ] collapse each to a 24-point rail and give the
// viewport its width; a drag on the left column's inner edge widens it, and
// the width comes back from settings.json in a new viewer.
TEST_F(ViewerTools, ColumnsCollapseResizeAndTheWidthPersists) {
  open(kMeshDir + "suzanne.obj");
  EXPECT_EQ(viewer_->viewports()[0].x, 307);
  EXPECT_EQ(viewer_->viewports()[0].width, 410);
  press('[');
  EXPECT_EQ(viewer_->viewports()[0].x, 24);
  EXPECT_EQ(viewer_->viewports()[0].width, kWidth - 24 - 307);
  press(']');
  EXPECT_EQ(viewer_->viewports()[0].width, kWidth - 48);
  press('[');
  press(']');
  EXPECT_EQ(viewer_->viewports()[0].width, 410) << "expanded again";

  frame_at({307, 300}, false);  // the splitter on the left column's edge
  frame_at({307, 300}, true);
  frame_at({337, 300}, true);
  frame_at({367, 300}, true);
  frame_at({367, 300}, false);
  EXPECT_NEAR(state_.settings.left_panel_width, 367.0f, 1.0f);
  EXPECT_EQ(viewer_->viewports()[0].x, static_cast<int>(state_.settings.left_panel_width));
  const auto file = dir_.path() / "settings.json";
  save_settings(state_.settings, file);
  AppState again(AppOptions{dir_.path(), false, false});
  again.settings = load_settings(file);
  EXPECT_EQ(again.settings.left_panel_width, state_.settings.left_panel_width);
  ASSERT_TRUE(open_mesh(again, kMeshDir + "suzanne.obj"));
  Viewer viewer(context_.gl(), again);
  viewer.frame(kWidth, kHeight);
  EXPECT_EQ(viewer.viewports()[0].x, static_cast<int>(state_.settings.left_panel_width));

  // Widths are clamped to what fits; a stored nonsense width falls back.
  EXPECT_EQ(column_width(0.0f, 340.0f, 1024.0f), 307.0f);
  EXPECT_EQ(column_width(0.0f, 340.0f, 1280.0f), 340.0f);
  EXPECT_EQ(column_width(5000.0f, 340.0f, 1024.0f), std::floor(0.45f * 1024.0f));
  EXPECT_EQ(column_width(10.0f, 340.0f, 1024.0f), 220.0f);
}

}  // namespace
}  // namespace r3m::viewer
