#include "r3m/stylize/run_estimate.h"

#include <algorithm>
#include <chrono>

#include "r3m/mesh/primitives.h"
#include "r3m/remesh/remesh.h"
#include "r3m/stylize/session.h"

namespace r3m {
namespace {

double second_iteration_seconds(const StylizeConfig& config, int level, std::unique_ptr<Guidance> guidance) {
  StylizeConfig c = config;
  c.remesh = false;
  c.iterations = std::max<int64_t>(c.iterations, 2);
  c.memory_check = false;  // an estimate, not a run: the caller compares the memory itself
  Session session(make_icosphere(level), c, std::move(guidance));
  session.set_snapshot_fields(false);
  session.step();
  const auto start = std::chrono::steady_clock::now();
  session.step();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

IterationCost calibrate_iteration_cost(const StylizeConfig& config,
                                       const std::function<std::unique_ptr<Guidance>()>& make_guidance) {
  constexpr int kSmall = 4, kLarge = 6;  // 2,562 and 40,962 vertices
  const double small = second_iteration_seconds(config, kSmall, make_guidance());
  const double large = second_iteration_seconds(config, kLarge, make_guidance());
  const double per_vertex = std::max(0.0, (large - small) / (40962.0 - 2562.0));
  return {std::max(0.0, small - per_vertex * 2562.0), per_vertex};
}

RunEstimate estimate_run(const StylizeConfig& config, std::size_t input_vertices, std::size_t input_edges,
                         const IterationCost& cost, const GuidanceFootprint& footprint, const MemoryRoom* room) {
  RunEstimate e;
  e.input_vertices = input_vertices;
  e.first_seconds = cost.seconds(input_vertices);
  RemeshOptions options = config.remesh_options;
  if (room && config.memory_check) {
    const auto fit = static_cast<std::size_t>(
        vertices_that_fit(shape_of(config, static_cast<std::int64_t>(input_vertices), footprint), *room));
    e.memory_capped = fit < vertex_budget(input_vertices, options, input_edges);
    options.max_vertices = std::min(options.max_vertices, fit);
  }
  // Iteration i runs at the size the passes before it left (a pass ends its iteration).
  std::size_t vertices = input_vertices;
  for (int64_t i = 1; i <= config.iterations; ++i) {
    e.total_seconds += cost.seconds(vertices);
    if (config.remesh && i % config.remesh_every == 0) {
      vertices = std::max(vertices, pass_target_vertices(vertices, input_vertices, options, input_edges));
    }
  }
  e.final_vertices = vertices;
  e.final_seconds = cost.seconds(vertices);
  e.memory = projected_iteration_memory(shape_of(config, static_cast<std::int64_t>(vertices), footprint));
  return e;
}

}  // namespace r3m
