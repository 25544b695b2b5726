#pragma once
/// What a run will cost, before it starts: its vertex count after the remesh
/// passes, seconds per iteration, the time to the end and the memory, from a
/// calibration measured on this machine (the viewer shows it by Start).
#include <cstddef>
#include <functional>
#include <memory>

#include "r3m/guidance/guidance.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/memory_model.h"

namespace r3m {

/// Seconds of one iteration as a line in the vertex count.
struct IterationCost {
  double fixed_seconds = 0;       ///< at no vertices: CLIP's images, the image buffers
  double seconds_per_vertex = 0;  ///< the style field, the rasterizer's geometry, Adam
  double seconds(std::size_t vertices) const { return fixed_seconds + seconds_per_vertex * static_cast<double>(vertices); }
};

/// The calibration: times the second of two iterations (the first warms the
/// heap and the thread pool up) of `config`, remeshing off, on icospheres of
/// 2,562 and 40,962 vertices, with a guidance `make_guidance` builds for
/// each. About twice a default iteration at each size (2-6 s with ViT-B/32).
IterationCost calibrate_iteration_cost(const StylizeConfig& config,
                                       const std::function<std::unique_ptr<Guidance>()>& make_guidance);

struct RunEstimate {
  std::size_t input_vertices = 0;
  std::size_t final_vertices = 0;  ///< at most: every pass grows by growth_per_pass up to the budget (and the memory cap)
  double first_seconds = 0;        ///< per iteration at the input's size
  double final_seconds = 0;        ///< per iteration at final_vertices
  double total_seconds = 0;        ///< config.iterations, each at its projected size
  MemoryNeed memory;               ///< an iteration at final_vertices
  bool memory_capped = false;      ///< final_vertices is the memory cap, not the budget
};

/// The estimate of `config` on an input of `input_vertices` (and
/// `input_edges`, the budget's 1:4 cap) whose guidance has `footprint`.
/// With `room`, the passes are capped as a run with memory_check caps them.
RunEstimate estimate_run(const StylizeConfig& config, std::size_t input_vertices, std::size_t input_edges,
                         const IterationCost& cost, const GuidanceFootprint& footprint,
                         const MemoryRoom* room = nullptr);

}  // namespace r3m
