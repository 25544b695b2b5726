// The viewer's frame loop on an OSMesa context, over a live Session with the
// tiny CLIP fixture: frames keep coming while the optimizer works (and while
// it is stuck inside an iteration), new snapshots reach the GPU, display
// modes change the pixels, and the run folder is written.
#include <gtest/gtest.h>
#include <imgui.h>
#include <imgui_internal.h>  // the active field's text (InputTextState)
#include <stb_image.h>

#include <ATen/ATen.h>

#include <chrono>
#include <cstdlib>
#include <condition_variable>
#include <fstream>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "../common/gif_decode.h"
#include "../common/temp_dir.h"
#include "actions.h"
#include "frame_harness.h"
#include "gl/offscreen_context.h"
#include "panels/panels.h"
#include "r3m/render/image_io.h"
#include "viewer.h"

namespace r3m::viewer {
namespace {

using Clock = std::chrono::steady_clock;
const std::string kData = R3M_SHARED_DATA;

// A guidance that holds the worker inside loss() until the test lets go:
// frames drawn meanwhile prove the UI never waits for an iteration.
struct Gate {
  std::mutex mutex;
  std::condition_variable cv;
  bool entered = false, released = false, returned = false;
};

class BlockingGuidance : public Guidance {
 public:
  explicit BlockingGuidance(std::shared_ptr<Gate> gate) : gate_(std::move(gate)) {}
  at::Tensor loss(const RenderSet& set) override {
    std::unique_lock<std::mutex> lock(gate_->mutex);
    gate_->entered = true;
    gate_->cv.notify_all();
    gate_->cv.wait_for(lock, std::chrono::seconds(60), [this] { return gate_->released; });
    gate_->returned = true;
    return set.images.mean();
  }
  std::string describe() const override { return "blocking test guidance"; }

 private:
  std::shared_ptr<Gate> gate_;
};

// A turntable hook that holds the export's worker after its first chunk
// until the test lets go (the gate's `entered` says it got there).
TurntableExport::FrameHook hold_first_chunk(std::shared_ptr<Gate> gate) {
  return [gate](std::int64_t) {
    std::unique_lock<std::mutex> lock(gate->mutex);
    if (gate->entered) return;
    gate->entered = true;
    gate->cv.notify_all();
    gate->cv.wait_for(lock, std::chrono::seconds(60), [&] { return gate->released; });
  };
}

bool wait_entered(Gate& gate) {
  std::unique_lock<std::mutex> lock(gate.mutex);
  return gate.cv.wait_for(lock, std::chrono::seconds(120), [&] { return gate.entered; });
}

void release(Gate& gate) {
  std::lock_guard<std::mutex> lock(gate.mutex);
  gate.released = true;
  gate.cv.notify_all();
}

// Names in a folder (the run folder after an export: no temp file may stay).
std::set<std::string> names_in(const std::filesystem::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) names.insert(entry.path().filename());
  return names;
}

bool logged(const LogBuffer& log, const std::string& needle) {
  for (const LogLine& line : log.lines())
    if (line.text.find(needle) != std::string::npos) return true;
  return false;
}

StylizeConfig small_config() {
  StylizeConfig c;
  c.iterations = 200;
  c.n_views = 2;
  c.render_size = 64;
  c.nsf.width = 64;
  c.nsf.fourier_features = 64;
  c.remesh_every = 2;
  c.prior_every = 2;
  return c;
}

class FrameLoop : public ::testing::Test {
 protected:
  static constexpr int kWidth = 1024, kHeight = 640;
  FrameLoop() : context_(kWidth, kHeight), imgui_(kWidth, kHeight), state_(AppOptions{dir_.path(), false, false}) {
    state_.settings.model = kData + "/clip/tiny-clip.pt";
    state_.settings.vocab = kData + "/clip/bpe_simple_vocab_16e6.txt.gz";
    state_.settings.output_root = (dir_.path() / "runs").string();
    state_.config = small_config();
    state_.prompt.text = "a red monkey";
  }
  // Draws frames until `done` or the deadline; returns whether `done` held.
  template <typename Done>
  bool draw_until(Viewer& viewer, Done done, std::chrono::seconds deadline = std::chrono::seconds(180)) {
    const auto end = Clock::now() + deadline;
    while (!done()) {
      if (Clock::now() > end) return false;
      viewer.frame(kWidth, kHeight);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  // R3M_SCREENSHOT_DIR=$PWD/docs keeps the last frame drawn as docs/NAME.
  void keep_screenshot(const std::string& name) {
    const char* dir = std::getenv("R3M_SCREENSHOT_DIR");
    if (!dir) return;
    const auto rgb = context_.read_rgb();
    const at::Tensor image = at::from_blob(const_cast<std::uint8_t*>(rgb.data()), {kHeight, kWidth, 3}, at::kByte)
                                 .permute({2, 0, 1})
                                 .to(at::kFloat)
                                 .div(255);
    write_png(std::filesystem::path(dir) / name, image);
  }

  testing::TempDir dir_;
  OffscreenContext context_;
  ImGuiScope imgui_;
  AppState state_;
};

// Pixels of the viewport (between the panel columns) that differ between two frames.
int changed_viewport_pixels(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, int width,
                            int height) {
  int changed = 0;
  for (int y = 60; y < height; ++y) {
    for (int x = 360; x < width - 380; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
      const int d = std::abs(a[i] - b[i]) + std::abs(a[i + 1] - b[i + 1]) + std::abs(a[i + 2] - b[i + 2]);
      changed += d > 30;
    }
  }
  return changed;
}

TEST_F(FrameLoop, DisplayModesChangeTheViewportPixels) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  viewer.frame(kWidth, kHeight);
  const auto colors = context_.read_rgb();
  state_.display.surface = Surface::Heatmap;
  viewer.frame(kWidth, kHeight);
  const auto heat = context_.read_rgb();
  state_.display.surface = Surface::Grey;
  state_.display.wireframe = true;
  viewer.frame(kWidth, kHeight);
  const auto wire = context_.read_rgb();
  // Suzanne covers ~15 % of the 284 x 580 viewport at the framing distance:
  // each mode must recolor at least 2000 of those pixels.
  EXPECT_GT(changed_viewport_pixels(colors, heat, kWidth, kHeight), 2000);
  EXPECT_GT(changed_viewport_pixels(heat, wire, kWidth, kHeight), 2000);
  EXPECT_EQ(viewer.mesh_renderer().vertex_count(), 510u);
  EXPECT_EQ(context_.gl().GetError(), static_cast<GLenum>(GL_NO_ERROR));
}

// Export > Viewport PNG: the viewport alone as RGBA, the background fully
// transparent, the mesh opaque with its own colors.
TEST_F(FrameLoop, ViewportPngIsTheMeshOnATransparentBackground) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  state_.display.surface = Surface::Grey;
  Viewer viewer(context_.gl(), state_);
  viewer.frame(kWidth, kHeight);
  const auto path = dir_.path() / "viewport.png";
  state_.pending_viewport_png = path;
  viewer.frame(kWidth, kHeight);
  ASSERT_TRUE(std::filesystem::exists(path)) << state_.banner_error;
  int width = 0, height = 0, channels = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> rgba(stbi_load(path.c_str(), &width, &height, &channels, 4), stbi_image_free);
  ASSERT_TRUE(rgba);
  EXPECT_EQ(channels, 4);
  EXPECT_LT(width, kWidth) << "the viewport, not the window";
  int clear = 0, opaque = 0;
  for (int p = 0; p < width * height; ++p) {
    const stbi_uc a = rgba.get()[4 * p + 3];
    clear += a == 0;
    opaque += a == 255;
  }
  // Suzanne covers ~15 % of the viewport: most pixels clear, thousands opaque.
  EXPECT_GT(clear, width * height / 2);
  EXPECT_GT(opaque, 2000);
  EXPECT_EQ(rgba.get()[3], 0) << "a corner is background";
  EXPECT_TRUE(state_.pending_viewport_png.empty());
}

TEST(TransparentScreenshot, AlphaAndColorFollowFromBlackAndWhiteBackgrounds) {
  // An opaque red pixel, a background pixel and an edge pixel 60 % covered by grey 100.
  const std::vector<std::uint8_t> black = {200, 0, 0, 0, 0, 0, 60, 60, 60};
  const std::vector<std::uint8_t> white = {200, 0, 0, 255, 255, 255, 162, 162, 162};
  const std::vector<std::uint8_t> rgba = transparent_from_black_and_white(black, white);
  EXPECT_EQ(rgba, (std::vector<std::uint8_t>{200, 0, 0, 255, 0, 0, 0, 0, 100, 100, 100, 153}));
}

// Mouse and keys through ImGui's io, as the GLFW backend feeds them.
TEST_F(FrameLoop, ViewportInputOrbitsZoomsFramesAndUndoesWhilePanelsKeepTheMouse) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  ImGuiIO& io = ImGui::GetIO();
  auto frame_at = [&](float x, float y, bool down) {
    io.MousePos = ImVec2(x, y);
    io.MouseDown[0] = down;
    viewer.frame(kWidth, kHeight);
  };
  frame_at(500, 320, false);
  frame_mesh(state_);  // framed for this viewport's shape, now that a frame has laid it out
  const float azimuth = state_.camera.azimuth, framed = state_.camera.distance;
  frame_at(500, 320, true);
  frame_at(550, 320, true);  // 50 px right in the viewport
  frame_at(550, 320, false);
  EXPECT_NEAR(state_.camera.azimuth - azimuth, 50 * 0.008f, 1e-4f);
  frame_at(100, 300, true);  // the same drag over the left panel
  frame_at(150, 300, true);
  frame_at(150, 300, false);
  EXPECT_NEAR(state_.camera.azimuth - azimuth, 50 * 0.008f, 1e-4f) << "the panel keeps the mouse";
  frame_at(700, 500, true);  // the pointer jumps and presses in one frame, then releases: a pick, no orbit
  frame_at(700, 500, false);
  EXPECT_NEAR(state_.camera.azimuth - azimuth, 50 * 0.008f, 1e-4f) << "a jump is not a drag";
  io.MouseWheel = 1.0f;
  frame_at(500, 320, false);
  io.MouseWheel = 0.0f;
  EXPECT_NEAR(state_.camera.distance, framed * 0.9f, 1e-4f);
  auto press = [&](int key, bool ctrl) {
    io.KeyCtrl = ctrl;
    io.KeysDown[key] = true;
    viewer.frame(kWidth, kHeight);
    io.KeysDown[key] = false;
    io.KeyCtrl = false;
    viewer.frame(kWidth, kHeight);
  };
  press('F', false);
  EXPECT_NEAR(state_.camera.distance, framed, 1e-4f) << "F frames the mesh";
  press('S', false);
  ASSERT_TRUE(state_.display.split);
  ASSERT_EQ(viewer.viewports().size(), 2u);
  press('F', false);
  EXPECT_GT(state_.camera.distance, framed * 1.05f) << "a split half is narrower: F steps back to fit it";
  press('S', false);
  press('F', false);
  EXPECT_NEAR(state_.camera.distance, framed, 1e-4f) << "one viewport again";
  edit_field(state_, "radius", "2.5");
  press('0', false);
  EXPECT_NEAR(state_.camera.distance, 2.5f, 1e-5f) << "0: the optimizer's camera";
  press('Z', true);
  EXPECT_DOUBLE_EQ(state_.config.radius, 1.5) << "Ctrl+Z undoes the edit";
  state_.prompt.target = kData + "/meshes/horse.obj";
  apply_prompt(state_);
  press('Z', true);
  EXPECT_EQ(state_.prompt.target, "") << "Ctrl+Z undoes the target";
  press(' ', false);
  EXPECT_NE(state_.run.phase(), RunPhase::Idle) << "Space starts " << state_.banner_error;
  ASSERT_TRUE(draw_until(viewer, [&] { return state_.run.phase() == RunPhase::Running; })) << state_.banner_error;
  press(' ', false);
  EXPECT_EQ(state_.run.phase(), RunPhase::Paused) << "Space pauses";
  press(' ', false);
  EXPECT_EQ(state_.run.phase(), RunPhase::Running) << "and resumes";
  EXPECT_FALSE(state_.quit_requested);
  press('Q', true);
  EXPECT_TRUE(state_.quit_requested) << "Ctrl+Q quits as closing does (window.cpp's loop)";
  state_.run.stop();
}

// The window's policy (window.cpp): a frame only when needs_frame says so.
// Two seconds of 60 Hz ticks without input draw only the frames ImGui needs
// to settle (the window used to draw all 120); input and new snapshots draw.
TEST_F(FrameLoop, AnIdleViewerDrawsNothingUntilInputOrTheRunMovesOn) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  auto ticks = [&](int n, bool input) {
    int drawn = 0;
    for (int i = 0; i < n; ++i) {
      if (viewer.needs_frame(input && i == 0)) {
        viewer.frame(kWidth, kHeight);
        ++drawn;
      }
    }
    return drawn;
  };
  const int opening = ticks(120, false);
  EXPECT_GE(opening, 1) << "the opened mesh is drawn";
  EXPECT_LE(opening, 4);
  EXPECT_EQ(ticks(120, false), 0) << "idle: no frames";
  const int after_input = ticks(120, true);
  EXPECT_GE(after_input, 1);
  EXPECT_LE(after_input, 4) << "input draws a frame and a few to settle";

  start_run(state_);
  ASSERT_TRUE(state_.banner_error.empty()) << state_.banner_error;
  const auto end = Clock::now() + std::chrono::seconds(180);
  while (viewer.shown_iteration() < 3 && Clock::now() < end) {
    ticks(1, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_GE(viewer.shown_iteration(), 3) << "new snapshots draw frames without input";
  state_.run.pause();
  state_.run.session()->wait_until_parked();
  ticks(10, false);  // the last snapshot and the phase change
  EXPECT_EQ(ticks(120, false), 0) << "paused: no frames";
}

// Issue 16 item 10: nothing moves when a run starts or restarts. Every
// section header (left: Prompt..Display; right: Plots..Views) sits where it
// sat before Start, after the first iterations, and after Restart.
TEST_F(FrameLoop, SectionsStayPutWhenARunStartsAndRestarts) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  const char* sections[] = {"Prompt", "Mesh", "Run", "Display", "Plots", "Hyperparameters", "Export", "Log", "Views"};
  auto positions = [&] {
    std::vector<std::pair<float, float>> at;
    for (const char* name : sections) at.emplace_back(viewer.section_position(name).x, viewer.section_position(name).y);
    return at;
  };
  for (int i = 0; i < 3; ++i) viewer.frame(kWidth, kHeight);
  const auto before = positions();
  EXPECT_GT(before[3].second, before[2].second) << "Display below Run, both drawn";
  for (int restart = 0; restart < 2; ++restart) {
    start_run(state_);
    ASSERT_TRUE(state_.banner_error.empty()) << state_.banner_error;
    const std::int64_t from = viewer.shown_iteration();
    ASSERT_TRUE(draw_until(viewer, [&] { return state_.run.snapshot() && viewer.shown_iteration() >= 3 && viewer.shown_iteration() != from; }));
    viewer.frame(kWidth, kHeight);
    EXPECT_EQ(positions(), before) << (restart ? "after Restart" : "after Start");
  }
  state_.run.stop();
}

// Ctrl+click on a slider types a value: the keystrokes on the way ("0",
// "0.", "0.2") never reach the config; Enter applies "0.25" once.
TEST_F(FrameLoop, TypedValuesApplyOnEnterNotPerKeystroke) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  ImGuiIO& io = ImGui::GetIO();
  ImGuiScope::build_fonts();
  io.KeyMap[ImGuiKey_Enter] = 13;
  HyperparametersPanel panel;
  auto frame = [&] { panel_frame("hyperparameters", ImVec2(700, 600), [&] { panel.Draw(state_); }); };
  frame();
  const double before = state_.config.image_weight;
  ASSERT_NE(before, 0.25);
  io.MousePos = panel.widget_center("image_weight");
  ASSERT_GT(io.MousePos.x, 0) << "the Guidance group is open at first";
  io.KeyCtrl = true;
  io.MouseDown[0] = true;
  frame();
  io.MouseDown[0] = false;
  io.KeyCtrl = false;
  frame();
  for (const char c : std::string("0.25")) {
    io.AddInputCharacter(static_cast<unsigned int>(c));
    frame();
    EXPECT_EQ(state_.config.image_weight, before) << "after typing '" << c << "'";
  }
  io.KeysDown[13] = true;
  frame();
  io.KeysDown[13] = false;
  frame();
  EXPECT_DOUBLE_EQ(state_.config.image_weight, 0.25);
  EXPECT_TRUE(state_.undo.can_undo());
  undo(state_);
  EXPECT_EQ(state_.config.image_weight, before) << "one undo step for the typed value";
}

// The text of the field being edited (ImGui's copy while it is active).
std::string active_field_text() {
  const ImGuiInputTextState& edit = ImGui::GetCurrentContext()->InputTextState;
  return ImGui::GetActiveID() == edit.ID && edit.TextA.Data ? std::string(edit.TextA.Data) : std::string();
}

// A path field shows the file name first until clicked; the click edits the
// whole path (selected, as a URL bar does), and Enter shows the name again.
TEST(PathField, ShowsTheNameFirstAndEditsTheWholePath) {
  EXPECT_EQ(name_first("/home/user/meshes/deep/folder/horse.obj"), "horse.obj   /home/user/meshes/deep/folder");
  ImGuiScope imgui(800, 200);
  ImGuiScope::build_fonts();
  ImGuiIO& io = ImGui::GetIO();
  io.KeyMap[ImGuiKey_Enter] = 13;
  std::string path = "/home/user/meshes/deep/folder/horse.obj";
  bool entered = false;
  ImVec2 field;
  ImGuiID shown = 0;  // the name-first field's id (ImGui keeps no copy of a read-only field's text)
  auto frame = [&] {
    panel_frame("paths", ImVec2(300, 100), [&] {
      shown = ImGui::GetID("Mesh##shown");
      entered = path_input("Mesh", "mesh path", path, ImGuiInputTextFlags_EnterReturnsTrue) || entered;
      field = ImVec2(ImGui::GetItemRectMin().x + 20, 0.5f * (ImGui::GetItemRectMin().y + ImGui::GetItemRectMax().y));
    });
  };
  auto press = [&] {
    io.MousePos = field;
    io.MouseDown[0] = true;
    frame();
  };
  frame();
  press();
  EXPECT_EQ(ImGui::GetActiveID(), shown) << "the click lands on the name-first field";
  io.MouseDown[0] = false;
  for (int i = 0; i < 3; ++i) frame();
  EXPECT_EQ(active_field_text(), path) << "then the editable field has the focus and the whole path";
  for (const char c : std::string("/m/cow.obj")) {
    io.AddInputCharacter(static_cast<unsigned int>(c));
    frame();
  }
  EXPECT_EQ(path, "/m/cow.obj") << "typing replaced the selected path";
  EXPECT_FALSE(entered);
  tap(13, frame);
  EXPECT_TRUE(entered);
  EXPECT_EQ(ImGui::GetActiveID(), 0u);
  press();
  EXPECT_EQ(ImGui::GetActiveID(), shown) << "after Enter the name is shown first again";
}

// The Log's resize bar follows a drag from where it began, also when the
// pointer jumps and releases within one frame (xdotool, remote desktops).
TEST(LogResizeBar, FollowsADragThroughIo) {
  ImGuiScope imgui(600, 900);
  ImGuiScope::build_fonts();
  ImGuiIO& io = ImGui::GetIO();
  testing::TempDir dir;
  AppState state(AppOptions{dir.path(), false, false});
  LogPanel panel;
  auto frame = [&] { panel_frame("log", ImVec2(500, 880), [&] { panel.Draw(state); }); };
  frame();
  const float before = panel.height();
  const ImVec2 bar = panel.resize_bar();
  io.MousePos = bar;
  io.MouseDown[0] = true;
  frame();
  io.MousePos = ImVec2(bar.x, bar.y - 100);  // up: a taller log
  frame();
  EXPECT_FLOAT_EQ(panel.height(), before + 100);
  io.MousePos = ImVec2(bar.x, bar.y + 40);  // the jump and the release in one frame
  io.MouseDown[0] = false;
  frame();
  frame();
  EXPECT_FLOAT_EQ(panel.height(), before - 40);
}

// A valid value outside the slider's range asks first; Apply applies it as
// one undo step, Cancel leaves the config; outside the hard range it is
// refused with one line and no question.
TEST_F(FrameLoop, AnUnusualValueAsksBeforeItApplies) {
  ImGuiScope::build_fonts();
  ImGuiIO& io = ImGui::GetIO();
  io.KeyMap[ImGuiKey_Enter] = 13;
  HyperparametersPanel panel;
  auto frame = [&] { panel_frame("hyperparameters", ImVec2(700, 600), [&] { panel.Draw(state_); }); };
  auto type_into = [&](const std::string& field, const std::string& text) {
    io.KeyCtrl = true;  // ctrl+click types into a slider
    click(panel.widget_center(field), frame);
    io.KeyCtrl = false;
    for (const char c : text) {
      io.AddInputCharacter(static_cast<unsigned int>(c));
      frame();
    }
    tap(13, frame);
  };
  frame();
  const double before = state_.config.image_weight;
  type_into("image_weight", "25");  // usual 0 .. 10, valid from 0 up
  ASSERT_TRUE(panel.asking());
  EXPECT_EQ(panel.asking()->field, "image_weight");
  EXPECT_EQ(state_.config.image_weight, before) << "nothing applies before the answer";
  frame();
  click(panel.widget_center("##apply unusual"), frame);
  EXPECT_FALSE(panel.asking());
  EXPECT_DOUBLE_EQ(state_.config.image_weight, 25);
  undo(state_);
  EXPECT_EQ(state_.config.image_weight, before) << "one step";
  type_into("image_weight", "-1");  // past the hard bound
  EXPECT_FALSE(panel.asking()) << "an invalid value is not offered";
  EXPECT_NE(state_.banner_error.find("image_weight must be >= 0"), std::string::npos) << state_.banner_error;
  EXPECT_EQ(state_.config.image_weight, before);
}

TEST_F(FrameLoop, FramesKeepComingWhileTheSessionRunsAndWhileAnIterationIsStuck) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  start_run(state_);
  ASSERT_TRUE(state_.banner_error.empty()) << state_.banner_error;
  std::set<std::int64_t> shown;
  ASSERT_TRUE(draw_until(viewer,
                         [&] {
                           shown.insert(viewer.shown_iteration());
                           return viewer.shown_iteration() >= 4;
                         }))
      << "phase " << phase_name(state_.run.phase()) << " error " << state_.banner_error;
  EXPECT_GE(shown.size(), 3u) << "several snapshots reached the GPU one after another";
  EXPECT_GT(viewer.frames(), viewer.shown_iteration()) << "more frames than iterations";
  const auto snap = state_.run.snapshot();
  EXPECT_FALSE(state_.markers.passes.empty()) << "remesh passes at iterations 2 and 4 give markers";
  ASSERT_TRUE(draw_until(viewer, [&] { return viewer.mesh_renderer().vertex_count() > 0; }));

  // Hold the worker inside an iteration; the frame loop must go on.
  auto gate = std::make_shared<Gate>();
  state_.run.session()->set_guidance(std::make_unique<BlockingGuidance>(gate));
  ASSERT_TRUE(draw_until(viewer, [&] {
    std::lock_guard<std::mutex> lock(gate->mutex);
    return gate->entered;
  }));
  const std::int64_t frames_before = viewer.frames();
  for (int i = 0; i < 20; ++i) viewer.frame(kWidth, kHeight);
  {
    std::lock_guard<std::mutex> lock(gate->mutex);
    EXPECT_FALSE(gate->returned) << "the 20 frames were drawn while the iteration was stuck";
    gate->released = true;
  }
  gate->cv.notify_all();
  EXPECT_EQ(viewer.frames(), frames_before + 20);

  // A prompt edit while running, then stop and write the run folder.
  state_.prompt.text = "a blue monkey";
  apply_prompt(state_);
  ASSERT_TRUE(draw_until(viewer, [&] { return state_.run.session()->iteration() >= snap->iteration + 3; }));
  ASSERT_TRUE(write_run_folder(state_)) << state_.banner_error;
  const std::filesystem::path folder = state_.run_folder;
  for (const char* file : {"mesh.obj", "mesh.ply", "base.obj", "config.json", "log.jsonl", "checkpoint.pt"}) {
    EXPECT_TRUE(std::filesystem::exists(folder / file)) << file;
  }
  std::ifstream config(folder / "config.json");
  const std::string text{std::istreambuf_iterator<char>(config), std::istreambuf_iterator<char>()};
  EXPECT_NE(text.find("a blue monkey"), std::string::npos) << "the applied prompt is recorded";
  EXPECT_EQ(state_.run.phase(), RunPhase::Running) << "writing the folder does not end the run";
  const std::int64_t written = state_.written_iteration;
  ASSERT_TRUE(draw_until(viewer, [&] { return state_.run.session()->iteration() > written; }));

  // The viewport says where it went; Copy path puts the folder on the clipboard.
  viewer.frame(kWidth, kHeight);
  ASSERT_GT(viewer.copy_path_button().x, 0) << "the notice is shown";
  keep_screenshot("viewer-run-written.png");
  ImGuiIO& io = ImGui::GetIO();
  io.MousePos = viewer.copy_path_button();
  io.MouseDown[0] = true;
  viewer.frame(kWidth, kHeight);
  io.MouseDown[0] = false;
  viewer.frame(kWidth, kHeight);
  EXPECT_EQ(std::string(ImGui::GetClipboardText()), folder.string());
  EXPECT_TRUE(logged(state_.log, folder.string())) << "and the Log has the whole path";
}

}  // namespace
}  // namespace r3m::viewer

namespace r3m::viewer {
namespace {

// Export > Turntable GIF renders on a worker: while it is held after its
// first chunk the viewer keeps drawing (and asks to), nothing is on disk, and
// once let go the GIF appears whole, with no temp file beside it.
TEST_F(FrameLoop, TurntableExportLeavesTheFramesComingAndWritesTheWholeGif) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  auto gate = std::make_shared<Gate>();
  state_.turntable.set_frame_hook(hold_first_chunk(gate));
  Viewer viewer(context_.gl(), state_);
  viewer.frame(kWidth, kHeight);
  const std::filesystem::path path = export_turntable(state_);
  ASSERT_FALSE(path.empty()) << state_.banner_error;
  ASSERT_TRUE(wait_entered(*gate));
  const std::int64_t before = viewer.frames();
  for (int i = 0; i < 20; ++i) {
    EXPECT_TRUE(viewer.needs_frame(false)) << "the progress bar moves";
    viewer.frame(kWidth, kHeight);
  }
  EXPECT_EQ(viewer.frames(), before + 20);
  EXPECT_TRUE(state_.turntable.active());
  EXPECT_GT(state_.turntable.frames_done(), 0);
  EXPECT_LT(state_.turntable.frames_done(), 36);
  EXPECT_FALSE(std::filesystem::exists(path)) << "nothing on disk before the last frame";
  release(*gate);
  ASSERT_TRUE(draw_until(viewer, [&] { return !state_.turntable.active(); }));
  EXPECT_TRUE(state_.banner_error.empty()) << state_.banner_error;
  const testing::DecodedGif gif = testing::decode_gif(testing::slurp(path));
  EXPECT_EQ(gif.frames.size(), 36u);
  EXPECT_EQ(names_in(path.parent_path()), std::set<std::string>{path.filename().string()});
  EXPECT_TRUE(logged(state_.log, "saved a turntable as " + path.string()));
}

// Cancel while the worker is held: it stops after that chunk, and the run
// folder holds no GIF and no temp file.
TEST_F(FrameLoop, CancelledTurntableLeavesNoFile) {
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  auto gate = std::make_shared<Gate>();
  state_.turntable.set_frame_hook(hold_first_chunk(gate));
  Viewer viewer(context_.gl(), state_);
  const std::filesystem::path path = export_turntable(state_);
  ASSERT_FALSE(path.empty()) << state_.banner_error;
  ASSERT_TRUE(wait_entered(*gate));
  viewer.frame(kWidth, kHeight);
  state_.turntable.cancel();
  release(*gate);
  ASSERT_TRUE(draw_until(viewer, [&] { return !state_.turntable.active(); }));
  EXPECT_LT(state_.turntable.frames_done(), 36) << "stopped after the held chunk";
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(names_in(path.parent_path()).empty());
  EXPECT_TRUE(state_.banner_error.empty()) << "a cancel is no error: " << state_.banner_error;
  EXPECT_TRUE(logged(state_.log, "turntable cancelled"));
}

}  // namespace
}  // namespace r3m::viewer

namespace r3m::viewer {
namespace {

// The Run panel's pre-Start estimate: measured in the background once a mesh
// and guidance are there, then a run past the threshold asks before it starts.
// R3M_SCREENSHOT_DIR=docs keeps the confirmation's frame (docs/viewer-long-run.png).
TEST_F(FrameLoop, PreStartEstimateIsMeasuredAndALongRunAsksFirst) {
  state_.options.estimate_cost = true;
  ASSERT_TRUE(open_mesh(state_, kData + "/meshes/suzanne.obj"));
  Viewer viewer(context_.gl(), state_);
  ASSERT_TRUE(draw_until(viewer, [&] { return state_.estimate.has_value(); })) << state_.banner_error;
  EXPECT_EQ(state_.estimate->input_vertices, state_.document->input.n_vertices());
  EXPECT_GE(state_.estimate->final_vertices, state_.estimate->input_vertices);
  EXPECT_GT(state_.estimate->total_seconds, 0.0);
  EXPECT_GT(state_.estimate->memory.resident, 0.0);
  // As if the run were long: Start opens the confirmation instead of starting.
  state_.estimate->total_seconds = 2 * kLongRunSeconds;
  request_start(state_);
  ASSERT_TRUE(state_.confirm_start.has_value());
  EXPECT_EQ(state_.confirm_start->total_seconds, 2 * kLongRunSeconds) << "the popup shows the estimate that asked";
  viewer.frame(kWidth, kHeight);
  viewer.frame(kWidth, kHeight);
  EXPECT_TRUE(ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId));
  EXPECT_FALSE(state_.run.has_session()) << "nothing started yet";
  keep_screenshot("viewer-long-run.png");
}

}  // namespace
}  // namespace r3m::viewer
