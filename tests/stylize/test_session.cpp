// The stylizer end to end on small budgets.
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "../common/shared_data.h"
#include "../common/temp_dir.h"
#include "r3m/clip/clip.h"
#include "r3m/core/errors.h"
#include "r3m/guidance/clip_guidance.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/render/views.h"
#include "r3m/stylize/run_log.h"
#include "r3m/stylize/session.h"

namespace r3m {
namespace {

using testing::kData;

// A small, fast configuration: the method, scaled down for CI.
StylizeConfig small_config(int64_t iterations) {
  StylizeConfig c;
  c.iterations = iterations;
  c.n_views = 3;
  c.render_size = 64;
  c.nsf.width = 64;
  c.nsf.fourier_features = 64;
  c.remesh = false;
  return c;
}

TEST(Session, ZeroIterationsReproduceTheInput) {
  const Mesh input = make_icosphere(2, 2.0f);
  Session session(input, small_config(0), std::make_unique<TargetMeshGuidance>(make_cube()));
  const Mesh out = session.stylized_mesh();
  const MeshTensors a = to_tensors(input), b = to_tensors(out);
  EXPECT_TRUE(at::allclose(a.vertices, b.vertices, 1e-5, 1e-5));
  EXPECT_TRUE(at::equal(a.faces, b.faces));
  EXPECT_TRUE(at::equal(b.colors, at::full_like(b.colors, 0.5)));
}

TEST(Session, FirstStepIsAlongNormalsWithLambdaOne) {
  Session session(make_icosphere(2), small_config(5), std::make_unique<TargetMeshGuidance>(make_cube()));
  const IterationLog first = session.step();
  EXPECT_EQ(first.iteration, 1);
  EXPECT_DOUBLE_EQ(first.lambda, 1.0);
  EXPECT_GT(session.step().learning_rate, 0.0);
  EXPECT_EQ(session.snapshot()->history.size(), 2u);
}

TEST(Session, TargetMeshGuidanceHalvesChamferDistance) {
  StylizeConfig c = small_config(60);
  c.learning_rate = 5e-3;
  c.nsf.max_displacement = 0.4;  // the sphere must move far to become a head
  c.density_weight = 0;
  c.view_std = 2.0;
  Mesh suzanne = load_mesh(kData + "/meshes/suzanne.obj").mesh;
  Mesh target = suzanne;
  normalize(target);
  Session session(make_icosphere(3), c, std::make_unique<TargetMeshGuidance>(suzanne));
  const at::Tensor target_points = to_tensors(target).vertices;
  const double before = chamfer_distance(session.snapshot()->vertices, target_points);
  for (int i = 0; i < c.iterations; ++i) session.step();
  const double after = chamfer_distance(session.snapshot()->vertices, target_points);
  EXPECT_LT(after, 0.5 * before) << "Chamfer " << before << " -> " << after;
}

// Largest gap between each vertex's stylized position mirrored across x = 0
// and its mirror vertex's, over an input symmetric about that plane.
double mirror_gap(const Mesh& input, const Mesh& stylized) {
  const at::Tensor base = to_tensors(input).vertices, out = to_tensors(stylized).vertices;
  const at::Tensor flip = at::tensor({-1.f, 1.f, 1.f});
  const at::Tensor partner = at::cdist(base * flip, base).argmin(1);  // the mirror vertex of each
  EXPECT_LT((base.index_select(0, partner) - base * flip).abs().max().item<double>(), 1e-6) << "input not symmetric";
  return (out.index_select(0, partner) - out * flip).abs().max().item<double>();
}

TEST(Session, SymmetryKeepsASymmetricInputSymmetricUnderAnAsymmetricTarget) {
  // The teapot's spout and handle pull the sphere's two x halves apart.
  const Mesh teapot = load_mesh(kData + "/meshes/teapot.obj").mesh;
  const Mesh sphere = make_icosphere(3);
  double gap[2] = {0, 0};
  for (const Symmetry symmetry : {Symmetry::kNone, Symmetry::kX}) {
    StylizeConfig c = small_config(15);
    c.learning_rate = 5e-3;
    c.nsf.symmetry = symmetry;
    Session session(sphere, c, std::make_unique<TargetMeshGuidance>(teapot));
    for (int i = 0; i < c.iterations; ++i) session.step();
    gap[symmetry == Symmetry::kX] = mirror_gap(sphere, session.stylized_mesh());
  }
  EXPECT_GT(gap[0], 1e-3) << "the target should make an unconstrained field asymmetric";
  EXPECT_LT(gap[1], 1e-5);
}

TEST(Session, RemeshingDuringARunGrowsACube) {
  StylizeConfig c = small_config(20);
  c.remesh = true;
  c.remesh_every = 5;
  c.learning_rate = 5e-3;
  // All 8 corners of a cube have the same curvature, so the paper's Kbar/K
  // rule never splits it; the target-length rule grows it towards the budget.
  Session session(make_cube(), c, std::make_unique<TargetMeshGuidance>(make_icosphere(2)));
  std::size_t splits = 0, collapses = 0;
  for (int i = 0; i < c.iterations; ++i) {
    const IterationLog log = session.step();
    EXPECT_EQ(log.remesh.pass, log.iteration % c.remesh_every == 0) << "iteration " << log.iteration;
    splits += log.remesh.splits;
    collapses += log.remesh.collapses;
  }
  const Mesh out = session.base_mesh();
  EXPECT_EQ(splits - collapses, out.n_vertices() - 8u) << "a split adds one vertex, a collapse removes one";
  // log.jsonl keeps each pass's counts, and only on pass iterations.
  const IterationHistory history = session.snapshot()->history;
  const ParsedLog parsed = parse_log_jsonl(log_jsonl(history, {}));
  ASSERT_EQ(parsed.iterations.size(), history.size());
  for (std::size_t i = 0; i < history.size(); ++i) {
    EXPECT_EQ(parsed.iterations[i].remesh.pass, history[i].remesh.pass);
    EXPECT_EQ(parsed.iterations[i].remesh.splits, history[i].remesh.splits);
    EXPECT_EQ(parsed.iterations[i].remesh.collapses, history[i].remesh.collapses);
    EXPECT_EQ(parsed.iterations[i].terms.count("remesh"), 0u) << "counts, not a loss term";
  }
  EXPECT_GT(out.n_vertices(), 8u);
  const MeshStats s = compute_stats(out);
  EXPECT_TRUE(s.manifold);
  EXPECT_EQ(s.boundary_loops, 0u);
  EXPECT_EQ(s.euler, 2);
  EXPECT_EQ(session.snapshot()->ratio.size(0), static_cast<int64_t>(out.n_vertices()));
}

// A log line's pass counts must be counts: a resumed checkpoint whose
// history has others is refused (Session::resume turns the throw into one line).
TEST(RunLog, PassCountsThatAreNotCountsAreRefused) {
  const std::string line = R"({"iteration":1,"loss":0.5,"lambda":1,"lr":0.001,"vertices":8,"faces":12,)"
                           R"("skipped":false,"seconds":{})";
  EXPECT_FALSE(parse_log_jsonl(line + "}\n").iterations.at(0).remesh.pass) << "no key: no pass";
  EXPECT_ANY_THROW(parse_log_jsonl(line + R"(,"remesh":{"splits":"many","collapses":0,"flips":0}})"));
  EXPECT_ANY_THROW(parse_log_jsonl(line + R"(,"remesh":{"splits":3}})")) << "all three counts";
  EXPECT_ANY_THROW(parse_log_jsonl(line + R"(,"remesh":{"splits":-3,"collapses":0,"flips":0}})")) << "no wrap-around";
  std::string negative = line;
  negative.replace(negative.find("\"vertices\":8"), 12, "\"vertices\":-8");
  EXPECT_ANY_THROW(parse_log_jsonl(negative + "}\n")) << "the vertex count, too";
}

TEST(Session, SnapshotFieldsOffSkipsThemAndLeavesTheRunAsItWas) {
  StylizeConfig c = small_config(10);
  c.remesh = true;
  c.remesh_every = 5;
  Session with(make_cube(), c, std::make_unique<TargetMeshGuidance>(make_icosphere(2)));
  Session without(make_cube(), c, std::make_unique<TargetMeshGuidance>(make_icosphere(2)));
  without.set_snapshot_fields(false);
  for (int i = 0; i < c.iterations; ++i) {
    with.step();
    without.step();
  }
  const auto a = with.snapshot(), b = without.snapshot();
  EXPECT_GT(a->vertices.size(0), 8) << "the run should have remeshed";
  EXPECT_EQ(a->target_length.size(0), a->vertices.size(0));
  EXPECT_FALSE(b->mean_length.defined());
  EXPECT_FALSE(b->target_length.defined());
  EXPECT_TRUE(at::equal(a->vertices, b->vertices)) << "the fields are for display only";
  EXPECT_TRUE(at::equal(a->faces, b->faces));
}

TEST(Session, TinyClipRaisesTheTextRenderCosine) {
  const clip::Clip model =
      clip::Clip::load(kData + "/clip/tiny-clip.pt", kData + "/clip/bpe_simple_vocab_16e6.txt.gz");
  StylizeConfig c = small_config(40);
  c.learning_rate = 1e-2;
  c.density_weight = 0;
  ClipGuidanceOptions no_augment;
  no_augment.augment = false;  // train on what the measurement sees
  auto guidance = ClipGuidance::from_text(model, "a candle made of colorful crochet", no_augment);
  const ClipGuidance* probe = guidance.get();
  Session session(load_mesh(kData + "/meshes/candle.obj").mesh, c, std::move(guidance));
  // Fixed views, no augmentation: the same measurement before and after.
  const ViewSet views = sample_front_views({}, 123);
  const Cameras cameras = orbit_cameras(views.radius, views.elev, views.azim);
  RenderOptions options;
  options.size = 64;
  auto cosine = [&] {
    const auto snap = session.snapshot();
    return probe->similarity(render(snap->vertices, snap->faces, snap->colors, cameras, options).image);
  };
  const double before = cosine();
  for (int i = 0; i < c.iterations; ++i) session.step();
  const double after = cosine();
  // Random tiny weights give a weak signal: measured +0.014 here; 0.01 is the
  // stated margin (with the seed and thread count fixed the run is deterministic).
  EXPECT_GT(after, before + 0.01) << "cosine " << before << " -> " << after;
}

TEST(Session, WorkerPausesResumesAndStopsWithoutBlockingReaders) {
  Session session(make_icosphere(1), small_config(1000), std::make_unique<TargetMeshGuidance>(make_cube()));
  session.start();
  while (session.iteration() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  session.pause();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const int64_t paused_at = session.iteration();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_LE(session.iteration(), paused_at + 1) << "at most the iteration in flight finishes";
  const int64_t before_step = session.iteration();
  session.step_once();
  while (session.iteration() < before_step + 1) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_TRUE(session.set_field("nsf.sigma", "3")) << "needs a restart";
  EXPECT_FALSE(session.set_field("learning_rate", "0.001"));
  EXPECT_THROW(session.set_field("radius", "-1"), ConfigError);
  session.resume();
  while (session.iteration() < before_step + 3) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  session.stop();
  session.wait();
  const auto snap = session.snapshot();
  EXPECT_FALSE(snap->running);
  EXPECT_GE(snap->iteration, before_step + 3);
  EXPECT_DOUBLE_EQ(session.config().learning_rate, 0.001) << "applied at the next iteration";
  EXPECT_EQ(session.config().nsf.sigma, small_config(1000).nsf.sigma)
      << "a restart-only edit is not in force, so config() does not report it";
  EXPECT_EQ(snap->vertices.size(0), snap->colors.size(0));
}

// Issue 13: the viewer reads config() every frame and sets fields and the
// iteration callback while the worker applies them; ThreadSanitizer (scripts/
// sanitizers.sh thread) checks these accesses, this checks the values.
TEST(Session, LiveEditsWhileTheWorkerRunsAndAReaderPolls) {
  Session session(make_icosphere(1), small_config(40), std::make_unique<TargetMeshGuidance>(make_cube()));
  std::atomic<int64_t> seen{0};
  session.on_iteration([&](const IterationLog& log) { seen = log.iteration; });
  session.start();
  std::atomic<bool> done{false};
  std::thread reader([&] {
    while (!done) EXPECT_GE(session.config().learning_rate, 1e-4);
  });
  for (int i = 1; i <= 20; ++i) {
    session.set_field("learning_rate", std::to_string(1e-4 * i));
    session.on_iteration([&](const IterationLog& log) { seen = log.iteration; });  // replaced while called
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  session.wait();
  done = true;
  reader.join();
  EXPECT_DOUBLE_EQ(session.config().learning_rate, 2e-3) << "the last edit is the one in force";
  EXPECT_EQ(seen, 40) << "the callback in force saw the last iteration";
}

// The viewer stops a run to write its folder and starts it again.
TEST(Session, StartsAgainAfterStopAndAfterTheBudget) {
  Session session(make_icosphere(1), small_config(3), std::make_unique<TargetMeshGuidance>(make_cube()));
  session.start();
  session.stop();
  session.wait();
  EXPECT_FALSE(session.run_state().running);
  const int64_t stopped_at = session.iteration();
  session.start();  // a joinable, ended worker must not terminate the program
  session.wait();
  EXPECT_EQ(session.iteration(), 3);
  EXPECT_TRUE(session.run_state().finished);
  EXPECT_LE(stopped_at, 3);
  session.set_field("iterations", "5");
  session.start();
  session.wait();
  EXPECT_EQ(session.iteration(), 5) << "a larger budget continues the run";
}

TEST(Session, CheckpointAndResumeEqualAnUninterruptedRun) {
  StylizeConfig c = small_config(12);
  c.remesh = true;
  c.remesh_every = 5;
  c.prior_every = 3;
  c.learning_rate = 5e-3;
  c.remesh_options.alpha = 0.995f;
  auto guidance = [] { return std::make_unique<TargetMeshGuidance>(make_icosphere(2)); };
  Session straight(make_cube(), c, guidance());
  for (int i = 0; i < 12; ++i) straight.step();

  testing::TempDir dir;
  {
    Session first(make_cube(), c, guidance());
    for (int i = 0; i < 7; ++i) first.step();
    first.save_checkpoint(dir.path() / "checkpoint.pt");
  }
  const auto resumed = Session::resume(dir.path() / "checkpoint.pt", guidance());
  EXPECT_EQ(resumed->iteration(), 7);
  for (int i = 0; i < 5; ++i) resumed->step();
  const auto a = straight.snapshot(), b = resumed->snapshot();
  EXPECT_TRUE(at::equal(a->vertices, b->vertices)) << "bit-for-bit";
  EXPECT_TRUE(at::equal(a->colors, b->colors));
  EXPECT_TRUE(at::equal(a->faces, b->faces));
  EXPECT_TRUE(at::equal(a->ids, b->ids));
  // The budget counts from the run's input (the cube's 8 + 18 of a 1:4
  // subdivision), not from the remeshed mesh the checkpoint holds.
  EXPECT_EQ(b->vertex_budget, 26u);
  EXPECT_EQ(a->vertex_budget, b->vertex_budget);
  ASSERT_EQ(b->history.size(), 12u);
  EXPECT_EQ(a->history.back().loss, b->history.back().loss);
  EXPECT_GT(a->vertices.size(0), 8) << "the run remeshed, so ids and topology were restored too";
  EXPECT_THROW(Session::resume(dir.write("junk.pt", "not a checkpoint"), guidance()), InputError);
}

// A restart-only edit made during a run (the viewer's nsf.width) is not in
// force, so the checkpoint records the style field the run has: it resumes.
TEST(Session, ACheckpointAfterARestartOnlyEditResumes) {
  StylizeConfig c = small_config(10);
  auto guidance = [] { return std::make_unique<TargetMeshGuidance>(make_icosphere(2)); };
  testing::TempDir dir;
  {
    Session session(make_icosphere(1), c, guidance());
    session.step();
    EXPECT_TRUE(session.set_field("nsf.width", "32"));
    session.step();
    EXPECT_EQ(session.config().nsf.width, c.nsf.width);
    session.save_checkpoint(dir.path() / "checkpoint.pt");
  }
  const auto resumed = Session::resume(dir.path() / "checkpoint.pt", guidance());
  EXPECT_EQ(resumed->iteration(), 2);
  EXPECT_EQ(resumed->step().iteration, 3);
}

// The session keeps the NSF's encoding once every frequency is on (here from
// iteration 7 of 16: 8 frequencies) until a remesh pass (every 5): a resumed
// run recomputes it, so both must match before, across and after that.
TEST(Session, AKeptEncodingGivesTheRunThatRecomputingItGives) {
  StylizeConfig c = small_config(16);
  c.nsf.fourier_features = 8;
  c.remesh = true;
  c.remesh_every = 5;
  c.learning_rate = 5e-3;
  auto guidance = [] { return std::make_unique<TargetMeshGuidance>(make_icosphere(2)); };
  Session straight(make_cube(), c, guidance());
  for (int i = 0; i < 16; ++i) straight.step();
  for (const int stop_at : {3, 12}) {
    testing::TempDir dir;
    {
      Session first(make_cube(), c, guidance());
      for (int i = 0; i < stop_at; ++i) first.step();
      first.save_checkpoint(dir.path() / "checkpoint.pt");
    }
    const auto resumed = Session::resume(dir.path() / "checkpoint.pt", guidance());
    for (int i = stop_at; i < 16; ++i) resumed->step();
    EXPECT_TRUE(at::equal(straight.snapshot()->vertices, resumed->snapshot()->vertices)) << "resumed at " << stop_at;
    EXPECT_TRUE(at::equal(straight.snapshot()->colors, resumed->snapshot()->colors)) << "resumed at " << stop_at;
  }
  EXPECT_GT(straight.snapshot()->vertices.size(0), 8) << "the run remeshed";
}

// Live changes are events at the iteration they took effect; a checkpoint
// keeps them, so a resumed run's log.jsonl still lists the earlier ones.
TEST(Session, EventsRecordLiveChangesAndSurviveACheckpoint) {
  const StylizeConfig c = small_config(6);
  auto guidance = [] { return std::make_unique<TargetMeshGuidance>(make_icosphere(1)); };
  testing::TempDir dir;
  std::vector<RunEvent> before;
  {
    Session first(make_cube(), c, guidance());
    first.step();
    first.set_field("learning_rate", "0.002");
    first.step();
    first.set_guidance(guidance());
    first.step();
    before = first.events();
    first.save_checkpoint(dir.path() / "checkpoint.pt");
  }
  ASSERT_EQ(before.size(), 2u);
  EXPECT_EQ(before[0].after_iteration, 1);
  EXPECT_EQ(before[0].field, "learning_rate");
  EXPECT_EQ(before[0].value, "0.002");
  EXPECT_EQ(before[1].after_iteration, 2);
  EXPECT_EQ(before[1].field, "guidance");
  const auto resumed = Session::resume(dir.path() / "checkpoint.pt", guidance());
  const std::vector<RunEvent> after = resumed->events();
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_EQ(after[i].after_iteration, before[i].after_iteration);
    EXPECT_EQ(after[i].field, before[i].field);
    EXPECT_EQ(after[i].value, before[i].value);
  }
  EXPECT_EQ(resumed->snapshot()->history.size(), 3u) << "event lines are not iterations";
}

// A guidance that blows up on chosen iterations.
class ExplodingGuidance : public Guidance {
 public:
  at::Tensor loss(const RenderSet& set) override {
    ++calls_;
    const at::Tensor l = set.images.mean();
    return calls_ <= 3 ? l * std::numeric_limits<float>::quiet_NaN() : l;  // the first iteration's 3 sets
  }
  std::string describe() const override { return "exploding"; }

 private:
  int calls_ = 0;
};

TEST(Session, NonFiniteLossSkipsTheStepAndHalvesTheLearningRate) {
  StylizeConfig c = small_config(3);
  Session session(make_icosphere(1), c, std::make_unique<ExplodingGuidance>());
  const auto before = session.snapshot();
  const IterationLog bad = session.step();
  EXPECT_TRUE(bad.skipped);
  EXPECT_DOUBLE_EQ(bad.learning_rate, 0.5 * c.learning_rate);
  const IterationLog good = session.step();
  EXPECT_FALSE(good.skipped);
  EXPECT_DOUBLE_EQ(good.learning_rate, 0.5 * c.learning_rate) << "stays halved";
  EXPECT_TRUE(at::isfinite(session.snapshot()->vertices).all().item<bool>());
}

TEST(Session, RefusesAnInvalidConfigOrMissingGuidance) {
  StylizeConfig bad = small_config(10);
  bad.n_views = 0;
  EXPECT_THROW(Session(make_cube(), bad, std::make_unique<TargetMeshGuidance>(make_cube())), ConfigError);
  EXPECT_THROW(Session(make_cube(), small_config(1), nullptr), InputError);
}

TEST(Session, BackwardIsTimedPerStage) {
  Session session(make_icosphere(2), small_config(3), std::make_unique<TargetMeshGuidance>(make_cube()));
  session.step();
  const IterationLog log = session.step();
  double stages = 0;
  for (const char* stage : {"guidance_backward", "render_backward", "nsf_backward", "adam"}) {
    ASSERT_TRUE(log.seconds.count(stage)) << stage;
    EXPECT_GE(log.seconds.at(stage), 0.0) << stage;
    stages += log.seconds.at(stage);
  }
  EXPECT_LE(stages, log.seconds.at("backward") + 1e-9);
  EXPECT_GT(log.seconds.at("render_backward"), 0.0);
}

TEST(Session, SnapshotsShareTheHistoryInsteadOfCopyingIt) {
  Session session(make_icosphere(1), small_config(5), std::make_unique<TargetMeshGuidance>(make_cube()));
  session.step();
  const auto first = session.snapshot();
  session.step();
  session.step();
  const auto third = session.snapshot();
  ASSERT_EQ(first->history.size(), 1u) << "an old snapshot keeps its own length";
  ASSERT_EQ(third->history.size(), 3u);
  EXPECT_EQ(&first->history[0], &third->history[0]) << "one stored entry, not a copy per snapshot";
  EXPECT_EQ(third->history.back().iteration, 3);
}

IterationLog numbered(int64_t iteration) {
  IterationLog log;
  log.iteration = iteration;
  return log;
}

TEST(IterationHistory, CopiesSeeTheirPrefixAcrossChunks) {
  IterationHistory a;
  for (int i = 1; i <= 300; ++i) a.push_back(numbered(i));  // spans chunks of 64, 128, 256
  const IterationHistory b = a;
  a.push_back(numbered(301));
  EXPECT_EQ(b.size(), 300u);
  EXPECT_EQ(a.size(), 301u);
  int64_t expected = 1;
  for (const IterationLog& log : a) EXPECT_EQ(log.iteration, expected++);
  IterationHistory c = b;  // b's store has grown past c: appending to c must not touch a's entry 301
  c.push_back(numbered(-1));
  EXPECT_EQ(a[300].iteration, 301);
  EXPECT_EQ(c[300].iteration, -1);
  EXPECT_EQ(c[299].iteration, 300);
  EXPECT_EQ(a.to_vector().size(), 301u);
}

TEST(Session, Bf16StyleFieldEndsNearTheFp32Loss) {
  // 50 target-guided iterations at the default NSF size: bf16 matmuls with
  // fp32 master weights and Adam state. Measured here (2 threads): the final
  // losses differ by 2.4 %; the stated tolerance is 5 % of the fp32 loss.
  auto final_loss = [](Precision precision) {
    StylizeConfig c = small_config(50);
    c.nsf = NsfOptions{};
    c.precision = precision;
    c.learning_rate = 5e-3;
    c.density_weight = 0;
    Session session(make_icosphere(3), c,
                    std::make_unique<TargetMeshGuidance>(load_mesh(kData + "/meshes/suzanne.obj").mesh));
    double loss = 0;
    for (int i = 0; i < c.iterations; ++i) loss = session.step().loss;
    EXPECT_EQ(session.config().precision, precision);
    return loss;
  };
  const double fp32 = final_loss(Precision::Float32), bf16 = final_loss(Precision::BFloat16);
  RecordProperty("relative_gap_percent", std::to_string(100 * std::fabs(bf16 - fp32) / fp32));
  EXPECT_NEAR(bf16, fp32, 0.05 * fp32) << "fp32 " << fp32 << " bf16 " << bf16;
}

TEST(Session, AutoPrecisionIsResolvedAndDraftRendersTwoViews) {
  StylizeConfig c = small_config(1);
  c.draft = true;
  Session session(make_icosphere(1), c, std::make_unique<TargetMeshGuidance>(make_cube()));
  EXPECT_EQ(session.config().precision, effective_precision(Precision::Auto));
  EXPECT_EQ(front_view_options(session.config()).n_views, 2);
  session.step();
  EXPECT_EQ(session.snapshot()->views.size(0), 2);
  c.draft = false;
  EXPECT_EQ(front_view_options(c).n_views, 3);
}

}  // namespace
}  // namespace r3m
