#include "r3m/stylize/memory_model.h"

#include <algorithm>
#include <cmath>
#include <array>
#include <limits>
#include <stdexcept>
#include <vector>

#include "r3m/stylize/session.h"

namespace r3m {
namespace {

struct Measurement {
  Precision precision;
  std::int64_t vertices, images, render_size, retained_elements, guidance_parameters;
  double resident_mib, address_mib;
};

const std::vector<Measurement>& measurements() {
  static const std::vector<Measurement> rows = {
#include "memory_measurements.inc"
  };
  return rows;
}

// What an iteration holds: the NSF's activations and the rasterizer's
// vertex and face buffers (per vertex; a vertex-images term came out
// negative, as collinear), its image buffers (per pixel), the guidance's
// activations (per image) and what it holds beside its weights (oneDNN's
// packed bf16 copies). Scaled so that each is about 1 at a default run.
constexpr int kFeatures = 5;
std::array<double, kFeatures> features(const RunShape& s) {
  const double n = static_cast<double>(s.images);
  return {1.0, static_cast<double>(s.vertices) / 1e4,
          n * static_cast<double>(s.render_size * s.render_size) / 5e5,
          n * static_cast<double>(s.retained_elements) / 1e8, static_cast<double>(s.guidance_parameters) / 1e8};
}

// Fitted on iterations of 10,000 vertices and more, where a run meets its
// limits; below, an iteration needs less than 600 MiB, and the reserve
// covers the model's error there (docs/memory.md shows every row).
constexpr std::int64_t kFittedFrom = 10000;

struct Fit {
  std::array<double, kFeatures> resident{}, address{};
  // The smallest iteration measured: below the fitted range the line falls
  // under what any iteration needs (thread pools, the first buffers).
  double least_resident = 0, least_address = 0;
};

// Solves the k x k system m x = rhs in place (Gaussian elimination with
// partial pivoting). Not BLAS: the model runs where memory is short, and
// OpenBLAS spins forever when the mmap of its first buffer fails.
std::array<double, kFeatures> solve(std::array<std::array<double, kFeatures>, kFeatures> m,
                                    std::array<double, kFeatures> rhs) {
  for (int col = 0; col < kFeatures; ++col) {
    int pivot = col;
    for (int r = col + 1; r < kFeatures; ++r) {
      if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
    }
    std::swap(m[col], m[pivot]);
    std::swap(rhs[col], rhs[pivot]);
    if (m[col][col] == 0) throw std::logic_error("the memory model's measurements do not determine its terms");
    for (int r = 0; r < kFeatures; ++r) {
      if (r == col) continue;
      const double f = m[r][col] / m[col][col];
      for (int k = col; k < kFeatures; ++k) m[r][k] -= f * m[col][k];
      rhs[r] -= f * rhs[col];
    }
  }
  for (int k = 0; k < kFeatures; ++k) rhs[k] /= m[k][k];
  return rhs;
}

// Least squares of the relative error (rows weighted by 1 / measured) on
// the measurements of `precision` (fp32's where it has none): the normal
// equations, for the resident and the address-space columns.
Fit fit(Precision precision) {
  std::vector<const Measurement*> rows;
  for (const Measurement& m : measurements()) {
    if (m.precision == precision && m.vertices >= kFittedFrom) rows.push_back(&m);
  }
  if (rows.size() < kFeatures) {
    if (precision != Precision::Float32) return fit(Precision::Float32);
    throw std::logic_error("memory_measurements.inc has too few fp32 rows to fit the memory model");
  }
  std::array<std::array<double, kFeatures>, kFeatures> normal{};
  std::array<double, kFeatures> resident{}, address{};
  for (const Measurement* m : rows) {
    auto x = features(RunShape{m->vertices, m->images, m->render_size, m->precision, m->retained_elements,
                               m->guidance_parameters});
    for (double& v : x) v /= m->resident_mib;
    for (int i = 0; i < kFeatures; ++i) {
      for (int k = 0; k < kFeatures; ++k) normal[i][k] += x[i] * x[k];
      resident[i] += x[i];
      address[i] += x[i] * m->address_mib / m->resident_mib;
    }
  }
  Fit out{solve(normal, resident), solve(normal, address), 0, 0};
  bool first = true;
  for (const Measurement& m : measurements()) {
    if (m.precision != precision) continue;
    out.least_resident = first ? m.resident_mib : std::min(out.least_resident, m.resident_mib);
    out.least_address = first ? m.address_mib : std::min(out.least_address, m.address_mib);
    first = false;
  }
  return out;
}

double dot(const std::array<double, kFeatures>& c, const std::array<double, kFeatures>& x) {
  double sum = 0;
  for (int k = 0; k < kFeatures; ++k) sum += c[k] * x[k];
  return sum;
}

// The fitted line, not floored: what vertices_that_fit solves.
MemoryNeed line(const Fit& f, const RunShape& shape) {
  const auto x = features(shape);
  return {dot(f.resident, x), dot(f.address, x)};
}

Fit fit_of(const RunShape& shape) {
  return fit(shape.precision == Precision::BFloat16 ? Precision::BFloat16 : Precision::Float32);
}

}  // namespace

std::vector<MemoryMeasurement> memory_measurements() {
  std::vector<MemoryMeasurement> out;
  for (const Measurement& m : measurements()) {
    out.push_back({RunShape{m.vertices, m.images, m.render_size, m.precision, m.retained_elements,
                            m.guidance_parameters},
                   MemoryNeed{m.resident_mib, m.address_mib}});
  }
  return out;
}

MemoryTerms memory_terms(Precision precision) {
  const Fit f = fit(precision);
  return {std::vector<double>(f.resident.begin(), f.resident.end()),
          std::vector<double>(f.address.begin(), f.address.end())};
}

RunShape shape_of(const StylizeConfig& config, std::int64_t vertices, const GuidanceFootprint& footprint) {
  const double weights[] = {config.weight_full, config.weight_local, config.weight_displ};
  const auto sets = std::count_if(std::begin(weights), std::end(weights), [](double w) { return w != 0; });
  RunShape shape;
  shape.vertices = vertices;
  shape.images = sets * front_view_options(config).n_views;
  shape.render_size = config.render_size;
  shape.precision = effective_precision(config.precision);
  shape.retained_elements = footprint.elements_per_image;
  shape.guidance_parameters = footprint.parameters;
  return shape;
}

MemoryNeed projected_iteration_memory(const RunShape& shape) {
  const Fit f = fit_of(shape);
  const MemoryNeed on_line = line(f, shape);
  return {std::max(f.least_resident, on_line.resident), std::max(f.least_address, on_line.address)};
}

bool fits(const MemoryNeed& need, const MemoryRoom& room) {
  return need.resident * kMemoryMargin + kMemoryReserveMib <= room.resident &&
         need.address * kMemoryMargin + kMemoryReserveMib <= room.address;
}

std::int64_t vertices_that_fit(const RunShape& shape, const MemoryRoom& room) {
  // Linear in the vertex count: the need at no vertices and per vertex.
  constexpr std::int64_t kStep = 10000;
  RunShape none = shape, step = shape;
  none.vertices = 0;
  step.vertices = kStep;
  const Fit f = fit_of(shape);
  const MemoryNeed base = line(f, none), more = line(f, step);
  double cap = std::numeric_limits<double>::max();
  const auto limit = [&](double room_mib, double at_zero, double at_step) {
    if (at_step <= at_zero) return;
    const double usable = std::max(0.0, (room_mib - kMemoryReserveMib) / kMemoryMargin);
    cap = std::min(cap, (usable - at_zero) / (at_step - at_zero) * kStep);
  };
  limit(room.resident, base.resident, more.resident);
  limit(room.address, base.address, more.address);
  constexpr double kUnbounded = static_cast<double>(std::numeric_limits<std::int64_t>::max() / 2);
  return static_cast<std::int64_t>(std::clamp(cap, static_cast<double>(shape.vertices), kUnbounded));
}

std::string describe(const RunShape& shape) {
  return std::to_string(shape.images) + " images at " + std::to_string(shape.render_size) + " px, " +
         precision_name(shape.precision) + ", " + std::to_string(shape.vertices) + " vertices";
}

}  // namespace r3m
