// The pre-Start estimate's arithmetic (vertex growth pass by pass, the time
// summed over the iterations, the memory cap) and its calibration.
#include <gtest/gtest.h>

#include "r3m/guidance/target_guidance.h"
#include "r3m/mesh/primitives.h"
#include "r3m/remesh/remesh.h"
#include "r3m/stylize/run_estimate.h"
#include "small_run.h"

namespace r3m {
namespace {

StylizeConfig thirty_iterations() {
  StylizeConfig c;
  c.iterations = 30;
  c.remesh_every = 10;
  c.remesh_options.growth_per_pass = 0.5f;
  c.remesh_options.budget_factor = 3.95f;
  return c;
}

TEST(RunEstimate, GrowsPassByPassAndSumsEachIterationAtItsSize) {
  const IterationCost cost{0.1, 1e-5};
  // 1,000 vertices and 3,000 edges: a budget of about 3,950 (3.95 x, and 3.95 / 4 x the 1:4's 4,000).
  const RunEstimate e = estimate_run(thirty_iterations(), 1000, 3000, cost, {});
  EXPECT_EQ(e.input_vertices, 1000u);
  EXPECT_EQ(e.final_vertices, 3375u) << "1,000 -> 1,500 -> 2,250 -> 3,375 after the passes of 10, 20 and 30";
  EXPECT_DOUBLE_EQ(e.first_seconds, 0.11);
  EXPECT_DOUBLE_EQ(e.final_seconds, 0.1 + 0.03375);
  EXPECT_NEAR(e.total_seconds, 10 * 0.11 + 10 * 0.115 + 10 * 0.1225, 1e-12);
  EXPECT_GT(e.memory.resident, 0);
  EXPECT_FALSE(e.memory_capped);
}

TEST(RunEstimate, TheBudgetStopsTheGrowthAndNoRemeshKeepsTheInput) {
  StylizeConfig c = thirty_iterations();
  c.iterations = 100;
  EXPECT_EQ(estimate_run(c, 1000, 3000, {0.1, 1e-5}, {}).final_vertices, vertex_budget(1000, c.remesh_options, 3000));
  c.remesh = false;
  const RunEstimate still = estimate_run(c, 1000, 3000, {0.1, 1e-5}, {});
  EXPECT_EQ(still.final_vertices, 1000u);
  EXPECT_NEAR(still.total_seconds, 100 * 0.11, 1e-9);
}

TEST(RunEstimate, TheMemoryCapsTheProjectionAsTheRunWould) {
  StylizeConfig c = thirty_iterations();
  c.iterations = 100;
  MemoryRoom room;
  room.resident = 1e9;
  room.address = 1e9;
  const std::size_t budget = vertex_budget(50000, c.remesh_options, 150000);
  EXPECT_EQ(estimate_run(c, 50000, 150000, {0.1, 1e-5}, {}, &room).final_vertices, budget);
  room.resident = 1500;  // a GiB and a half
  const RunEstimate capped = estimate_run(c, 50000, 150000, {0.1, 1e-5}, {}, &room);
  EXPECT_TRUE(capped.memory_capped);
  EXPECT_LT(capped.final_vertices, budget);
  EXPECT_EQ(capped.final_vertices,
            static_cast<std::size_t>(std::max<std::int64_t>(50000, vertices_that_fit(shape_of(c, 50000, {}), room))));
}

TEST(RunEstimate, CalibrationMeasuresAFixedAndAPerVertexCost) {
  const IterationCost cost = calibrate_iteration_cost(
      testing::small_run_config(10), [] { return std::make_unique<TargetMeshGuidance>(make_cube()); });
  EXPECT_GE(cost.fixed_seconds, 0.0);
  EXPECT_GT(cost.seconds_per_vertex, 0.0) << "40,962 vertices cost more than 2,562";
}

}  // namespace
}  // namespace r3m
