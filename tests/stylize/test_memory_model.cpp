// The memory model against fresh measurements, the budget cap's arithmetic,
// and a session that runs short of memory: refused before its first
// iteration, capped at a remesh pass, or an OutOfMemoryError that loses nothing.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <ATen/ATen.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "r3m/core/errors.h"
#include "r3m/core/memory.h"
#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/memory_model.h"
#include "r3m/stylize/outputs.h"
#include "r3m/stylize/session.h"
#include "small_run.h"

namespace r3m {
namespace {

// The output of a command (its stdout), "" when it fails.
std::string output_of(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "";
  std::string out;
  std::array<char, 256> buffer{};
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) out.append(buffer.data(), n);
  return pclose(pipe) == 0 ? out : "";
}

TEST(MemoryModel, PredictsIterationsItWasNotFittedOn) {
  const Precision precision = effective_precision(Precision::Auto);
  const std::string name = precision == Precision::BFloat16 ? "bf16" : "fp32";
  // level, views per set, render size: none of them a row of the fit.
  const std::array<std::array<int, 3>, 3> sizes = {{{5, 4, 256}, {6, 3, 192}, {6, 2, 288}}};
  for (const auto& [level, views, size] : sizes) {
    const std::string row = output_of(std::string("'") + R3M_MEASURE_MEMORY + "' target " + name + " " +
                                      std::to_string(level) + " " + std::to_string(views) + " " + std::to_string(size));
    ASSERT_FALSE(row.empty()) << "r3m_measure_memory failed at level " << level;
    long long vertices = 0, images = 0, render = 0, elements = 0, parameters = 0;
    double resident = 0, address = 0;
    char kind[16] = {};
    ASSERT_EQ(std::sscanf(row.c_str(), "{Precision::%15[A-Za-z0-9], %lld, %lld, %lld, %lld, %lld, %lf, %lf}", kind,
                          &vertices, &images, &render, &elements, &parameters, &resident, &address),
              8)
        << row;
    const MemoryNeed model =
        projected_iteration_memory(RunShape{vertices, images, render, precision, elements, parameters});
    EXPECT_NEAR(model.resident, resident, 0.15 * resident) << row;
  }
}

TEST(MemoryModel, CapKeepsTheIterationWithinTheRoom) {
  RunShape shape{20000, 15, 224, Precision::Float32, 0, 0};
  MemoryRoom room;
  room.resident = 1500;
  room.address = 1e9;
  const std::int64_t cap = vertices_that_fit(shape, room);
  ASSERT_GT(cap, shape.vertices);
  const auto need_at = [&](std::int64_t vertices) {
    RunShape next = shape;
    next.vertices = vertices;
    return projected_iteration_memory(next);  // all of it: what a smaller iteration freed is not reused
  };
  EXPECT_TRUE(fits(need_at(cap), room));
  EXPECT_FALSE(fits(need_at(cap + cap / 50 + 100), room)) << "the cap is the largest that fits, not a floor";
  // need x 1.25 + 128 MiB: an iteration of 100 MiB needs 253 MiB free.
  EXPECT_TRUE(fits(MemoryNeed{100, 100}, MemoryRoom{253, 253, ""}));
  EXPECT_FALSE(fits(MemoryNeed{100, 100}, MemoryRoom{252, 1e9, ""}));
  EXPECT_FALSE(fits(MemoryNeed{100, 100}, MemoryRoom{1e9, 252, ""}));
  room.resident = 100;  // less than the reserve: no growth at all
  EXPECT_EQ(vertices_that_fit(shape, room), shape.vertices);
  room.resident = 1e12;  // nothing bounds it
  EXPECT_GT(vertices_that_fit(shape, room), std::int64_t(1000000000));
}

// Lowers the soft address-space limit to `room_mib` above the use now, for
// the object's life (the hard limit stays, so the old one comes back).
class AddressLimit {
 public:
  explicit AddressLimit(double room_mib) {
    getrlimit(RLIMIT_AS, &saved_);
    rlimit lower = saved_;
    lower.rlim_cur = static_cast<rlim_t>((memory_use().address + room_mib) * 1024 * 1024);
    setrlimit(RLIMIT_AS, &lower);
  }
  ~AddressLimit() { setrlimit(RLIMIT_AS, &saved_); }

 private:
  rlimit saved_{};
};

TEST(MemoryModel, RoomReadsTheAddressSpaceLimit) {
  const MemoryRoom unlimited = memory_room();
  AddressLimit limit(500);
  const MemoryRoom room = memory_room();
  EXPECT_NEAR(room.address, 500, 5);
  EXPECT_GT(room.resident, 0);
  EXPECT_LE(room.resident, unlimited.resident * 1.5 + 64) << "resident room is not the address limit's";
}

TEST(SessionMemory, ARunThatCannotFitIsRefusedBeforeItsFirstIteration) {
  Session session(make_icosphere(3), testing::small_run_config(3), std::make_unique<TargetMeshGuidance>(make_cube()));
  AddressLimit limit(64);  // below the reserve
  try {
    session.step();
    FAIL() << "expected OutOfMemoryError";
  } catch (const OutOfMemoryError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("does not fit in memory"), std::string::npos) << message;
    EXPECT_NE(message.find("642 vertices"), std::string::npos) << message;
    EXPECT_NE(message.find("RLIMIT_AS"), std::string::npos) << message;
    EXPECT_NE(message.find("n_views"), std::string::npos) << "what to lower: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(session.iteration(), 0);
}

TEST(SessionMemory, ALiveEditThatAsksForMoreIsCheckedAgain) {
  Session session(make_icosphere(3), testing::small_run_config(5), std::make_unique<TargetMeshGuidance>(make_cube()));
  session.step();
  AddressLimit limit(200);  // enough for the iteration as it is, not for 16 views of 512 px per set
  EXPECT_EQ(session.step().iteration, 2) << "no check while the run does not ask for more";
  session.set_field("n_views", "16");
  session.set_field("render_size", "512");
  EXPECT_THROW(session.step(), OutOfMemoryError);
  EXPECT_EQ(session.iteration(), 2);
}

// Target guidance that, while armed, asks libtorch for 256 TiB: its CPU
// allocator fails as it does when memory runs out.
class GreedyGuidance : public TargetMeshGuidance {
 public:
  GreedyGuidance() : TargetMeshGuidance(make_cube()) {}
  at::Tensor loss(const RenderSet& set) override {
    if (armed) at::empty({std::int64_t(1) << 46}, at::kFloat);
    return TargetMeshGuidance::loss(set);
  }
  bool armed = false;
};

TEST(SessionMemory, AnAllocationLibtorchRefusesIsAnOutOfMemoryErrorThatLosesNothing) {
  auto owned = std::make_unique<GreedyGuidance>();
  GreedyGuidance& guidance = *owned;
  Session session(make_icosphere(2), testing::small_run_config(5), std::move(owned));
  session.step();
  const at::Tensor vertices = session.snapshot()->vertices.clone();
  guidance.armed = true;
  try {
    session.step();
    FAIL() << "expected OutOfMemoryError";
  } catch (const OutOfMemoryError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("out of memory in the guidance of iteration 2 at 162 vertices"), std::string::npos)
        << message;
    EXPECT_NE(message.find("262144.0 GiB asked for"), std::string::npos) << "how much: " << message;
    EXPECT_NE(message.find("budget_factor"), std::string::npos) << "what to lower: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "no frame list: " << message;
  }
  EXPECT_EQ(session.iteration(), 1);
  EXPECT_TRUE(at::equal(session.snapshot()->vertices, vertices));
  guidance.armed = false;
  EXPECT_EQ(session.step().iteration, 2) << "the run goes on";
}

TEST(SessionMemory, ARemeshPassIsCappedToTheRoomAndSaysSo) {
  StylizeConfig c = testing::small_run_config(10);
  c.remesh_every = 10;
  c.remesh_options.budget_factor = 3.95f;
  c.remesh_options.growth_per_pass = 4;
  c.remesh_options.red_green = true;
  c.remesh_options.sizing.activity_exponent = 0;
  c.remesh_options.sizing.persistence_min = 0;
  Session session(make_icosphere(3), c, std::make_unique<TargetMeshGuidance>(make_cube()));
  for (int i = 0; i < 9; ++i) session.step();
  // Address space for the 642 vertices to grow to about 1,200, not to the budget's 2,530.
  const RunShape shape = session.run_shape();
  MemoryRoom room{1e9, kMemoryReserveMib, ""};
  while (vertices_that_fit(shape, room) < 1200) room.address += 0.25;
  IterationLog pass;
  {
    AddressLimit limit(room.address + 1);
    pass = session.step();
  }
  EXPECT_NE(pass.notice.find("remesh budget capped at"), std::string::npos) << pass.notice;
  EXPECT_GT(pass.vertices, 642u) << "it still grows: " << pass.notice;
  EXPECT_LE(pass.vertices, 1250u) << pass.notice;
}

TEST(SessionMemory, ACheckpointIsWrittenBeforeEachRemeshPass) {
  StylizeConfig c = testing::small_run_config(12);
  c.remesh_every = 5;
  c.checkpoint_every = 0;  // only the pre-pass ones, and the last
  c.render_every = 0;
  Session session(make_icosphere(2), c, std::make_unique<TargetMeshGuidance>(make_cube()));
  const auto dir = std::filesystem::temp_directory_path() / ("r3m-prepass-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir / "renders");
  std::vector<int64_t> present_at;
  run_with_outputs(session, c, dir, {}, [&](const IterationLog& log) {
    if (std::filesystem::exists(dir / "checkpoint.pt")) present_at.push_back(log.iteration);
  });
  std::filesystem::remove_all(dir);
  ASSERT_FALSE(present_at.empty());
  EXPECT_EQ(present_at.front(), 5) << "written after iteration 4, before the pass of iteration 5";
}

}  // namespace
}  // namespace r3m
