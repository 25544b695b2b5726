// The viewer's state and actions without a window: settings, undo, markers,
// heatmap ranges, opening meshes, live edits, exports.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <chrono>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>
#include <limits>
#include <random>
#include <thread>

#include "../common/gif_decode.h"
#include "../common/temp_dir.h"
#include "actions.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/normalize.h"
#include "viewer.h"

namespace r3m::viewer {
namespace {

const std::string kMeshes = std::string(R3M_SHARED_DATA) + "/meshes/";

AppOptions test_options(const testing::TempDir& dir) { return {dir.path() / "settings", false}; }

TEST(UndoStack, UndoesAndRedoesInOrderAndDropsNoOps) {
  UndoStack stack;
  stack.record({"learning_rate", "0.0005", "0.001"});
  stack.record({"radius", "1.5", "1.5"});  // no change: not an edit
  stack.record({"radius", "1.5", "2.0"});
  EXPECT_EQ(stack.size(), 2u);
  EXPECT_EQ(stack.undo().field, "radius");
  const FieldEdit first = stack.undo();
  EXPECT_EQ(first.before, "0.0005");
  EXPECT_FALSE(stack.can_undo());
  EXPECT_EQ(stack.redo().field, "learning_rate");
  stack.record({"n_views", "5", "3"});
  EXPECT_FALSE(stack.can_redo()) << "a new edit clears the redo side";
  EXPECT_THROW((UndoStack{}.undo()), InputError);
}

TEST(Settings, RoundTripAndCorruptFileFallsBackToDefaults) {
  testing::TempDir dir;
  AppSettings s;
  s.prompt = "a vase made of gold";
  s.target_mesh = "/meshes/horse.obj";
  s.window_width = 1000;
  for (int i = 0; i < 12; ++i) s.remember_mesh("m" + std::to_string(i) + ".obj");
  s.remember_mesh("m5.obj");
  EXPECT_EQ(s.recent_meshes.size(), AppSettings::kMaxRecent);
  EXPECT_EQ(s.recent_meshes.front(), "m5.obj");
  EXPECT_EQ(std::count(s.recent_meshes.begin(), s.recent_meshes.end(), "m5.obj"), 1);
  save_settings(s, dir / "cfg/settings.json");
  const AppSettings back = load_settings(dir / "cfg/settings.json");
  EXPECT_EQ(back.prompt, s.prompt);
  EXPECT_EQ(back.target_mesh, s.target_mesh);
  EXPECT_EQ(back.window_width, 1000);
  EXPECT_EQ(back.recent_meshes, s.recent_meshes);
  EXPECT_EQ(back.output_root, default_output_root().string());
  EXPECT_NE(default_output_root().string().find("textr3mesh/runs"), std::string::npos) << "XDG, not ./runs";
  EXPECT_EQ(load_settings(dir.write("old.json", R"({"output_root": "runs"})")).output_root,
            default_output_root().string())
      << "an earlier default is no choice";
  EXPECT_EQ(load_settings(dir.write("chose.json", R"({"output_root": "./runs"})")).output_root, "./runs");
  std::string warning;
  const AppSettings fallback = load_settings(dir.write("bad.json", "{not json"), &warning);
  EXPECT_NE(warning.find("unreadable"), std::string::npos) << warning;
  EXPECT_EQ(fallback.window_width, 1280);
  EXPECT_TRUE(load_settings(dir / "missing.json", &warning).last_mesh.empty());
}

TEST(Heatmap, RobustRangeIgnoresInfinityAndOutliers) {
  std::vector<float> values(1000);
  for (int i = 0; i < 1000; ++i) values[i] = static_cast<float>(i) / 999.0f;
  values[10] = std::numeric_limits<float>::infinity();  // Kbar/K where the curvature is zero
  values[20] = 1e6f;
  const auto [lo, hi] = robust_range(values);
  EXPECT_NEAR(lo, 0.02f, 0.01f);
  EXPECT_NEAR(hi, 0.98f, 0.01f);
  EXPECT_EQ(robust_range({}).second, 1.0f);
}

// Kbar/K spans decades: the log scale spreads them; a value <= 0 keeps the linear one.
TEST(Heatmap, LogScaleOnlyWhenEveryValueIsPositive) {
  std::vector<float> ratio = {0.37f, 1.0f, 10.0f, std::numeric_limits<float>::infinity(), std::nanf("")};
  ASSERT_TRUE(take_log10(ratio));
  EXPECT_NEAR(ratio[0], std::log10(0.37f), 1e-6f);
  EXPECT_EQ(ratio[1], 0.0f);
  EXPECT_NEAR(ratio[2], 1.0f, 1e-6f);
  EXPECT_TRUE(std::isinf(ratio[3]));
  std::vector<float> signed_values = {-1.0f, 2.0f};
  EXPECT_FALSE(take_log10(signed_values));
  EXPECT_EQ(signed_values[1], 2.0f) << "left as it was";
  std::vector<float> none;
  EXPECT_FALSE(take_log10(none));
}

TEST(Markers, NewestPassOpaqueOlderFadedAndTogglesFilter) {
  MarkerHistory history;
  for (int64_t it = 10; it <= 40; it += 10) {
    RemeshReport r;
    r.splits.push_back({});
    r.splits.back().position = Vec3(static_cast<float>(it), 0, 0);
    r.collapses.push_back({});
    history.add(it, r, 3);
  }
  history.add(40, {}, 3);  // the same pass seen in a later snapshot: not added twice
  ASSERT_EQ(history.passes.size(), 3u) << "keeps fade_passes passes";
  DisplaySettings d;
  d.fade_passes = 3;
  const std::vector<Marker> all = build_markers(history, d);
  ASSERT_EQ(all.size(), 6u);
  EXPECT_FLOAT_EQ(all.back().color.a, 1.0f);  // collapse of the newest pass
  EXPECT_NEAR(all.front().color.a, 1.0f / 3.0f, 1e-6) << "oldest pass fades";
  EXPECT_FLOAT_EQ(all.front().position.x, 20.0f);
  d.show_collapses = false;
  EXPECT_EQ(build_markers(history, d).size(), 3u);
  EXPECT_GT(all[4].color.g, all[5].color.g) << "splits green, collapses red";

  // On the stylized mesh a marker sits at its vertex's displaced position.
  Snapshot snap;
  snap.ids = at::tensor(std::vector<int64_t>{0, 7}, at::kLong);
  snap.vertices = at::tensor(std::vector<float>{0, 0, 0, 1, 2, 3}, at::kFloat).view({2, 3});
  MarkerHistory one;
  RemeshReport r;
  r.splits.push_back({7, {0, 0}, Vec3(9, 9, 9)});
  r.splits.push_back({8, {0, 0}, Vec3(5, 5, 5)});  // not in the snapshot: base position
  one.add(3, r, 1);
  const std::vector<Marker> anchored = build_markers(one, d, marker_anchors(snap));
  ASSERT_EQ(anchored.size(), 2u);
  EXPECT_EQ(anchored[0].position, glm::vec3(1, 2, 3));
  EXPECT_EQ(anchored[1].position, glm::vec3(5, 5, 5));
}

// 20k markers on a sphere thin to at most 4000, spread over all of it: every
// octant keeps markers, and each kept one is one of the input's.
TEST(Markers, ThinningKeepsABoundedSpreadSubset) {
  std::vector<Marker> markers;
  std::mt19937 rng(3);
  std::normal_distribution<float> normal;
  for (int i = 0; i < 20000; ++i) {
    const glm::vec3 p = glm::normalize(glm::vec3(normal(rng), normal(rng), normal(rng)));
    markers.push_back({p, {0.2f, 0.9f, 0.3f, static_cast<float>(i) / 20000.f}});
  }
  EXPECT_EQ(thin_markers(markers, 20000).size(), 20000u) << "under the cap: unchanged";
  const std::vector<Marker> kept = thin_markers(markers, 4000);
  EXPECT_LE(kept.size(), 4000u);
  EXPECT_GE(kept.size(), 1000u);
  int octants[8] = {};
  for (const Marker& m : kept) {
    ++octants[(m.position.x > 0) | (m.position.y > 0) << 1 | (m.position.z > 0) << 2];
    EXPECT_NEAR(glm::length(m.position), 1.0f, 1e-5f);
  }
  for (int count : octants) EXPECT_GT(count, 50);
}

TEST(Actions, BadMeshGoesToTheBannerAndKeepsTheOpenOne) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  EXPECT_FALSE(open_mesh(state, (dir / "nope.obj").string()));
  EXPECT_NE(state.banner_error.find("does not exist"), std::string::npos) << state.banner_error;
  ASSERT_TRUE(open_mesh(state, kMeshes + "suzanne.obj"));
  EXPECT_FALSE(open_mesh(state, dir.write("bad.obj", "v nan 0 0\nf 1 1 1\n").string()));
  ASSERT_TRUE(state.document);
  EXPECT_EQ(state.document->stats.vertices, 510u) << "the earlier mesh stays open";
  EXPECT_EQ(state.settings.recent_meshes.front(), kMeshes + "suzanne.obj");
  const auto snap = state.current_snapshot();
  ASSERT_TRUE(snap);
  EXPECT_EQ(snap->vertices.size(0), 510);
  EXPECT_EQ(snap->ratio.size(0), 510) << "the heatmap works before a run";
}

TEST(Actions, EditsApplyValidateAndUndo) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(open_mesh(state, kMeshes + "suzanne.obj"));
  EXPECT_FALSE(edit_field(state, "learning_rate", "0.002"));
  EXPECT_DOUBLE_EQ(state.config.learning_rate, 0.002);
  EXPECT_TRUE(edit_field(state, "nsf.sigma", "7")) << "shapes the NSF: restart";
  EXPECT_FALSE(edit_field(state, "radius", "-1"));
  EXPECT_NE(state.banner_error.find("radius"), std::string::npos) << state.banner_error;
  EXPECT_DOUBLE_EQ(state.config.radius, 1.5) << "a bad value changes nothing";
  state.prompt.text = "a golden monkey";
  apply_prompt(state);
  state.prompt.text = "a wooden monkey";
  apply_prompt(state);
  undo(state);
  EXPECT_EQ(state.prompt.text, "a golden monkey");
  undo(state);
  EXPECT_EQ(state.prompt.text, "") << "before the first prompt edit";
  undo(state);
  EXPECT_EQ(state.config.nsf.sigma, NsfOptions{}.sigma);
  undo(state);
  EXPECT_DOUBLE_EQ(state.config.learning_rate, 5e-4);
  redo(state);
  EXPECT_DOUBLE_EQ(state.config.learning_rate, 0.002);
  EXPECT_EQ(field_value(state, "remesh_options.alpha"), "0.5");
  // A target edit, applied, undoes as one step; the prompt unchanged records none.
  state.prompt.target = kMeshes + "horse.obj";
  apply_prompt(state);
  EXPECT_EQ(state.settings.target_mesh, kMeshes + "horse.obj") << "settings.json keeps it";
  undo(state);
  EXPECT_EQ(state.prompt.target, "");
  EXPECT_EQ(state.prompt.text, "") << "the prompt stays";
  redo(state);
  EXPECT_EQ(state.prompt.target, kMeshes + "horse.obj");
  // The image prompt too, one step, the target untouched.
  state.prompt.image = std::string("cat.png");
  apply_prompt(state);
  undo(state);
  EXPECT_EQ(state.prompt.image, "");
  EXPECT_EQ(state.settings.image_prompt, "") << "what settings.json keeps follows the undo";
  EXPECT_EQ(state.prompt.target, kMeshes + "horse.obj");
  redo(state);
  EXPECT_EQ(state.prompt.image, std::string("cat.png"));
}

TEST(Actions, ExportWritesTheMeshInInputCoordinates) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(open_mesh(state, kMeshes + "horse.obj"));
  ASSERT_TRUE(export_mesh(state, dir / "out/horse.ply"));
  const Mesh back = load_mesh(dir / "out/horse.ply").mesh;
  const BoundingBox a = bounding_box(state.document->input), b = bounding_box(back);
  EXPECT_EQ(back.tri().n_vertices(), state.document->input.tri().n_vertices());
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.min[k], b.min[k], 1e-4f * (a.max[k] - a.min[k]));
    EXPECT_NEAR(a.max[k], b.max[k], 1e-4f * (a.max[k] - a.min[k]));
  }
  EXPECT_FALSE(export_mesh(state, dir / "out/horse.fbx"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out/horse.fbx"));
  EXPECT_FALSE(write_run_folder(state)) << "no run yet";
}

TEST(Actions, TurntableExportIsA36FrameGifOfTheShownIteration) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  EXPECT_TRUE(export_turntable(state).empty()) << "no mesh open";
  EXPECT_FALSE(state.banner_error.empty());
  ASSERT_TRUE(open_mesh(state, kMeshes + "horse.obj"));
  const std::filesystem::path path = export_turntable(state);
  ASSERT_FALSE(path.empty()) << state.banner_error;
  EXPECT_EQ(path.filename(), "turntable-it000000.gif");
  state.banner_error.clear();
  EXPECT_TRUE(export_turntable(state).empty()) << "one at a time";
  EXPECT_NE(state.banner_error.find("being written"), std::string::npos) << state.banner_error;
  state.banner_error.clear();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (!poll_turntable(state) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_FALSE(state.turntable.active());
  EXPECT_TRUE(state.banner_error.empty()) << state.banner_error;
  const testing::DecodedGif gif = testing::decode_gif(testing::slurp(path));
  EXPECT_EQ(gif.frames.size(), 36u);
  EXPECT_EQ(gif.width, 256);
}

TEST(Actions, ExportIterationWritesObjPlyAndGlbOfOneSnapshot) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(open_mesh(state, kMeshes + "horse.obj"));
  const std::vector<std::filesystem::path> paths = export_iteration(state);
  ASSERT_EQ(paths.size(), 3u) << state.banner_error;
  EXPECT_EQ(paths[2].filename(), "mesh-it000000.glb");
  const std::string glb = testing::slurp(paths[2]);
  ASSERT_GE(glb.size(), 12u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  const Mesh ply = load_mesh(paths[1]).mesh;
  EXPECT_EQ(ply.n_vertices(), state.document->input.n_vertices());
}

TEST(Actions, BadWeightsOrMissingGuidanceGoToTheBannerNotACrash) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  start_run(state);
  EXPECT_NE(state.banner_error.find("open a mesh"), std::string::npos) << state.banner_error;
  ASSERT_TRUE(open_mesh(state, kMeshes + "suzanne.obj"));
  state.prompt.text = "a golden monkey";
  state.settings.model = dir.write("weights.pt", "not a model").string();
  state.settings.vocab = std::string(R3M_SHARED_DATA) + "/clip/bpe_simple_vocab_16e6.txt.gz";
  start_run(state);
  std::string error;
  for (int i = 0; i < 2000 && error.empty(); ++i) {
    error = state.run.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(error.empty()) << "the failed start is reported";
  EXPECT_EQ(state.run.phase(), RunPhase::Idle);
  state.prompt.text.clear();
  state.banner_error.clear();
  start_run(state);  // no prompt, no image, no target
  for (int i = 0; i < 2000 && state.run.phase() == RunPhase::Starting; ++i) {
    if (const std::string e = state.run.poll(); !e.empty()) state.banner_error = e;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_NE(state.banner_error.find("write a prompt"), std::string::npos) << state.banner_error;
}

// Polls the run (as frames do) until `done`; false after about two minutes.
template <typename Done>
bool poll_until(AppState& state, Done done) {
  for (int i = 0; i < 12000; ++i) {
    if (const std::string e = state.run.poll(); !e.empty()) ADD_FAILURE() << e;
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// A small run with target-mesh guidance (no CLIP): an icosphere towards the cube.
bool start_target_run(AppState& state, int64_t iterations) {
  if (!open_mesh(state, std::string(R3M_SOURCE_DIR) + "/assets/meshes/icosphere3.obj")) return false;
  state.prompt.text.clear();
  state.prompt.target = std::string(R3M_SOURCE_DIR) + "/assets/meshes/cube.obj";
  state.config.iterations = iterations;
  state.config.n_views = 2;
  state.config.render_size = 64;
  start_run(state);
  return state.banner_error.empty();
}

// Target-mesh guidance (no CLIP): run to the budget, raise it, resume.
TEST(Actions, AFinishedRunContinuesWhenTheBudgetIsRaised) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(start_target_run(state, 3));
  auto wait_for = [&](RunPhase phase, int64_t iteration) {
    return poll_until(state, [&] {
      const auto snap = state.run.snapshot();
      return state.run.phase() == phase && snap && snap->iteration == iteration;
    });
  };
  ASSERT_TRUE(wait_for(RunPhase::Finished, 3));
  edit_field(state, "iterations", "5");
  state.run.resume();
  ASSERT_TRUE(wait_for(RunPhase::Finished, 5)) << "the raised budget is used";
  EXPECT_EQ(state.run.session()->config().iterations, 5);
}

// The Space key: Start with no run, Pause while running, Resume when paused.
TEST(Actions, SpaceStartsPausesAndResumes) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(start_target_run(state, 100000));
  state.run.reset();
  toggle_run(state);  // Start
  ASSERT_TRUE(poll_until(state, [&] { return state.run.phase() == RunPhase::Running; })) << state.banner_error;
  toggle_run(state);
  ASSERT_TRUE(poll_until(state, [&] { return state.run.phase() == RunPhase::Paused; }));
  const std::int64_t paused_at = state.run.session()->iteration();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_LE(state.run.session()->iteration(), paused_at + 1) << "at most the iteration in flight ends";
  toggle_run(state);
  ASSERT_TRUE(poll_until(state, [&] { return state.run.session()->iteration() > paused_at + 2; })) << "resumed";
  state.run.reset();
}

// A guidance whose loss is NaN: the Session skips the step; the UI says so.
class NanGuidance : public Guidance {
 public:
  at::Tensor loss(const RenderSet& set) override { return set.images.mean() * std::nanf(""); }
  std::string describe() const override { return "NaN"; }
};

TEST(Actions, ANonFiniteIterationReachesTheBanner) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(start_target_run(state, 50));
  std::string error;
  for (int i = 0; i < 12000 && error.empty(); ++i) {
    if (state.run.session() && state.run.session()->iteration() >= 1) {
      state.run.session()->set_guidance(std::make_unique<NanGuidance>());
    }
    error = state.run.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  state.run.reset();
}

std::size_t log_lines(const std::filesystem::path& folder) {
  std::ifstream in(folder / "log.jsonl");
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

std::int64_t iteration_of(const AppState& state) { return state.run.has_session() ? state.run.snapshot()->iteration : 0; }

// Issue 16: opening a mesh, Restart and Reset write a live run's unwritten
// iterations first; Write run folder and autosave leave the run going.
TEST(Actions, EndingALiveRunWritesItFirstAndWritingKeepsItGoing) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  state.settings.output_root = (dir.path() / "runs").string();
  ASSERT_TRUE(start_target_run(state, 100000)) << state.banner_error;
  ASSERT_TRUE(poll_until(state, [&] { return iteration_of(state) >= 2; }));

  EXPECT_FALSE(written_notice_shown(state));
  ASSERT_TRUE(write_run_folder(state)) << state.banner_error;
  const std::filesystem::path first = state.run_folder;
  EXPECT_TRUE(written_notice_shown(state)) << "the viewport says where it went";
  EXPECT_FALSE(written_notice_shown(state, std::chrono::steady_clock::now() + kNoticeSeconds));
  EXPECT_EQ(log_lines(first), static_cast<std::size_t>(state.written_iteration));
  EXPECT_EQ(state.run.phase(), RunPhase::Running);
  ASSERT_TRUE(poll_until(state, [&] { return iteration_of(state) > state.written_iteration + 1; }))
      << "the run goes on after the write";

  EXPECT_FALSE(autosave(state)) << "not due yet";
  const std::int64_t before_autosave = state.written_iteration;
  EXPECT_TRUE(autosave(state, std::chrono::steady_clock::now() + std::chrono::minutes(11)));
  EXPECT_GT(state.written_iteration, before_autosave);
  EXPECT_EQ(log_lines(first), static_cast<std::size_t>(state.written_iteration)) << "the same folder, rewritten";

  // A folder that cannot be written: the mesh is not opened, the run is kept.
  state.run_folder = dir.write("a-file", "x").string() + "/run";
  ASSERT_TRUE(poll_until(state, [&] { return iteration_of(state) > state.written_iteration; }));
  EXPECT_FALSE(open_mesh(state, kMeshes + "suzanne.obj"));
  EXPECT_NE(state.banner_error.find("the run was kept"), std::string::npos) << state.banner_error;
  EXPECT_TRUE(state.run.has_session());
  EXPECT_NE(state.document->stats.vertices, 510u) << "suzanne was not opened";

  state.run_folder = first.string();
  const std::int64_t live = iteration_of(state);
  ASSERT_TRUE(open_mesh(state, kMeshes + "suzanne.obj")) << state.banner_error;
  EXPECT_FALSE(state.run.has_session());
  EXPECT_GE(log_lines(first), static_cast<std::size_t>(live)) << "every iteration up to the open was written";

  ASSERT_TRUE(start_target_run(state, 100000)) << state.banner_error;
  ASSERT_TRUE(poll_until(state, [&] { return iteration_of(state) >= 1; }));
  const std::int64_t second_live = iteration_of(state);
  start_run(state);  // Restart
  ASSERT_TRUE(state.banner_error.empty()) << state.banner_error;
  std::vector<std::filesystem::path> folders;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "runs")) folders.push_back(entry.path());
  ASSERT_EQ(folders.size(), 2u) << "the restarted run got its own folder first";
  const std::filesystem::path second = folders[0] == first ? folders[1] : folders[0];
  EXPECT_GE(log_lines(second), static_cast<std::size_t>(second_live));
  // Each folder once, in order: what closing the window prints.
  ASSERT_EQ(state.folders_written.size(), 2u);
  EXPECT_EQ(state.folders_written[0], std::filesystem::absolute(first));
  EXPECT_EQ(state.folders_written[1], std::filesystem::absolute(second));
  state.run.reset();
}

// Run folders pile up (8 MB checkpoints): the session's older ones lose only their checkpoint.
TEST(Actions, OnlyTheNewestRunFoldersOfASessionKeepTheirCheckpoints) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  for (int i = 0; i < 5; ++i) {
    const std::filesystem::path folder = dir.path() / ("run" + std::to_string(i));
    std::filesystem::create_directories(folder);
    dir.write("run" + std::to_string(i) + "/checkpoint.pt", "x");
    dir.write("run" + std::to_string(i) + "/mesh.obj", "x");
    state.folders_written.push_back(folder);
  }
  const std::vector<std::filesystem::path> pruned = prune_checkpoints(state);
  ASSERT_EQ(pruned.size(), 5 - kCheckpointsKept);
  for (int i = 0; i < 5; ++i) {
    const std::filesystem::path folder = state.folders_written[i];
    EXPECT_EQ(std::filesystem::exists(folder / "checkpoint.pt"), i >= 5 - static_cast<int>(kCheckpointsKept)) << i;
    EXPECT_TRUE(std::filesystem::exists(folder / "mesh.obj")) << "only the checkpoint goes: " << i;
  }
  EXPECT_TRUE(prune_checkpoints(state).empty()) << "nothing left to prune";
}

// Offline (no CLIP weights) with a prompt and a target: Start and Apply
// follow one rule (the target guides, the prompt is ignored and the panel
// says so); the run folder's config.json names the guidance in force at the
// end and log.jsonl has a line for each live change.
TEST(Actions, StartAndApplyShareOneGuidanceRuleAndTheRunFolderRecordsLiveChanges) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  state.settings.output_root = (dir.path() / "runs").string();
  state.settings.model = (dir.path() / "no-weights.pt").string();
  state.prompt.text = "a golden ball";
  ASSERT_TRUE(start_target_run(state, 100000));
  state.prompt.text = "a golden ball";  // start_target_run clears it
  EXPECT_TRUE(usable_guidance(state).prompts_ignored);
  ASSERT_TRUE(poll_until(state, [&] { return iteration_of(state) >= 1; }));
  const std::string sphere = std::string(R3M_SOURCE_DIR) + "/assets/meshes/icosphere3.obj";
  state.prompt.target = sphere;
  EXPECT_TRUE(state.prompt.edited());
  apply_prompt(state);
  EXPECT_TRUE(state.banner_error.empty()) << state.banner_error;
  EXPECT_FALSE(state.prompt.edited());
  ASSERT_TRUE(poll_until(state, [&] { return !state.run.job_ready() && iteration_of(state) >= 3; }));
  ASSERT_TRUE(poll_until(state, [&] {
    const auto events = state.run.session()->events();
    return !events.empty() && events.back().field == "guidance";
  }));
  EXPECT_NE(state.run.session()->events().back().value.find("target mesh icosphere3.obj"), std::string::npos)
      << "the log names the target's file: " << state.run.session()->events().back().value;
  ASSERT_TRUE(write_run_folder(state)) << state.banner_error;
  std::ifstream config_file(std::filesystem::path(state.run_folder) / "config.json");
  const nlohmann::json config = nlohmann::json::parse(config_file);
  EXPECT_EQ(config["target_mesh"], sphere) << "the replaced target is not what config.json names";
  EXPECT_TRUE(config["prompts"].empty()) << "the ignored prompt is not in force";
  EXPECT_EQ(config["model"], state.settings.model);
  std::ifstream log(std::filesystem::path(state.run_folder) / "log.jsonl");
  std::vector<std::string> events;
  for (std::string line; std::getline(log, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("event")) {
      events.push_back(j["event"]);
      EXPECT_GE(j["after_iteration"].get<int>(), 1) << line;
    }
  }
  EXPECT_NE(std::find(events.begin(), events.end(), "target_mesh"), events.end());
  EXPECT_EQ(events.back(), "guidance");
  state.run.reset();
}

TEST(Actions, RecoverableDefectsNameTheLenientToggleAndAreListedWhenAccepted) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  const std::string cr = dir.write("cr.obj", "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r").string();
  EXPECT_FALSE(open_mesh(state, cr));
  EXPECT_NE(state.banner_error.find("Lenient read"), std::string::npos) << state.banner_error;
  EXPECT_EQ(state.banner_error.find("--lenient"), std::string::npos) << "no CLI wording: " << state.banner_error;
  state.settings.lenient_read = true;
  ASSERT_TRUE(open_mesh(state, cr)) << state.banner_error;
  EXPECT_NE(state.document->load_report.find("lone CR"), std::string::npos) << state.document->load_report;
  EXPECT_EQ(state.document->stats.faces, 1u);
}

TEST(Actions, RemeshPreviewGivesMarkersOnTheInput) {
  testing::TempDir dir;
  AppState state(test_options(dir));
  ASSERT_TRUE(open_mesh(state, kMeshes + "suzanne.obj"));
  preview_remesh(state);
  ASSERT_EQ(state.markers.passes.size(), 1u);
  const RemeshReport& r = state.markers.passes.back().second;
  EXPECT_GT(r.splits.size() + r.collapses.size() + r.flips.size(), 0u) << "suzanne has curvature contrast";
  EXPECT_EQ(state.document->normalized.tri().n_vertices(), 510u) << "the preview works on a copy";
}

TEST(Camera, OptimizerViewMatchesTheEngineEyeConvention) {
  OrbitCamera camera;
  camera.look_from(90, 0);
  camera.distance = 2;
  EXPECT_NEAR(camera.eye().z, 2.0f, 1e-5f) << "eye = r (cos e cos a, sin e, cos e sin a)";
  camera.orbit(0, 1e6f);
  EXPECT_LT(camera.elevation, glm::radians(89.01f)) << "clamped below the pole";
  camera.frame(glm::vec3(0), 1.0f);
  const glm::vec4 edge = camera.view_projection(1.0f) * glm::vec4(0, 1.0f, 0, 1);
  EXPECT_LT(std::abs(edge.y / edge.w), 1.0f) << "a framed sphere stays inside the view";
  // A split view's half is tall (aspect 0.5): the horizontal field of view decides.
  const float tall = 0.5f;
  const auto side = [&](const OrbitCamera& c) {
    const glm::vec4 p = c.view_projection(tall) *
                        glm::vec4(c.target + glm::normalize(glm::cross(c.eye() - c.target, glm::vec3(0, 1, 0))), 1);
    return std::abs(p.x / p.w);
  };
  EXPECT_GT(side(camera), 1.0f) << "framed for a square view, a tall one crops the sides";
  camera.frame(glm::vec3(0), 1.0f, tall);
  EXPECT_LT(side(camera), 1.0f) << "framed for the tall view, it fits";
}

TEST(Actions, StartAsksFirstPastAnHourOrTheFreeMemory) {
  RunEstimate e;
  e.total_seconds = kLongRunSeconds - 1;
  e.memory = {100, 100};
  const MemoryRoom room{1000, 1000, "MemAvailable"};
  EXPECT_FALSE(start_needs_confirmation(e, room));
  e.total_seconds = kLongRunSeconds + 1;
  EXPECT_TRUE(start_needs_confirmation(e, room)) << "past an hour";
  e.total_seconds = 60;
  e.memory = {800, 100};  // 800 x 1.25 + 128 > 1000
  EXPECT_TRUE(start_needs_confirmation(e, room)) << "past the free memory";
}

}  // namespace
}  // namespace r3m::viewer
