#pragma once
/// How much memory an iteration needs, and how many vertices a run can grow
/// to in the memory the process has. The model is linear in the run's shape
/// and fitted, by least squares, on the measurements in
/// src/memory_measurements.inc (scripts/measure_memory.sh regenerates them;
/// docs/memory.md shows them beside the model's predictions).
#include <cstdint>
#include <string>
#include <vector>

#include "r3m/core/memory.h"
#include "r3m/core/precision.h"
#include "r3m/guidance/guidance.h"
#include "r3m/stylize/config.h"

namespace r3m {

/// What an iteration's memory depends on.
struct RunShape {
  std::int64_t vertices = 0;
  std::int64_t images = 0;             ///< renders per iteration (sets x views per set)
  std::int64_t render_size = 224;      ///< pixels per side
  Precision precision = Precision::Float32;  ///< effective (never Auto)
  std::int64_t retained_elements = 0;  ///< per image, kept by the guidance (GuidanceFootprint)
  std::int64_t guidance_parameters = 0; ///< the guidance's weights (GuidanceFootprint)
};

/// The shape of an iteration of `config` at `vertices` with a guidance of `footprint`.
RunShape shape_of(const StylizeConfig& config, std::int64_t vertices, const GuidanceFootprint& footprint);

/// MiB of one iteration's peak above the process's use before the first
/// iteration: resident memory and address space.
struct MemoryNeed {
  double resident = 0, address = 0;
};
MemoryNeed projected_iteration_memory(const RunShape& shape);

/// A measured iteration: its shape and its peak above the use before it.
struct MemoryMeasurement {
  RunShape shape;
  MemoryNeed measured;
};
/// The measurements the model is fitted on (memory_measurements.inc).
std::vector<MemoryMeasurement> memory_measurements();

/// The model's coefficients for `precision`, MiB per unit of each term:
/// 1, 10k vertices, 500k image-pixels (10 images at 224^2 px), 1e8 retained
/// guidance elements (about 217 ViT-B/32 images) and 1e8 guidance weights.
struct MemoryTerms {
  std::vector<double> resident, address;
};
MemoryTerms memory_terms(Precision precision);

/// The margin a projection must fit with: need x kMemoryMargin plus
/// kMemoryReserveMib (the model's error, within 17 % on the rows it was
/// fitted on, and what the allocator and the remesher hold beside it).
constexpr double kMemoryMargin = 1.25;
constexpr double kMemoryReserveMib = 128;

/// Whether `need` fits in `room` with the margin.
bool fits(const MemoryNeed& need, const MemoryRoom& room);

/// The largest vertex count a run of `shape` may grow to in `room`: the
/// whole iteration at that size must fit, as if nothing were held. The
/// blocks a smaller iteration freed are too small for the larger one's
/// tensors (measured: the horse's pass from 21,867 to 84,244 vertices grew
/// the address space by 1.2 GiB, about the whole of the larger iteration).
/// Never below shape.vertices.
std::int64_t vertices_that_fit(const RunShape& shape, const MemoryRoom& room);

/// "5 views x 3 sets at 224 px, bf16, 21,867 vertices".
std::string describe(const RunShape& shape);

}  // namespace r3m
