#include "r3m/remesh/sizing.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_map>

#include "detail.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace {

using Vec3d = OpenMesh::Vec3d;
using remesh_detail::to_d;

// Area-weighted vertex normals (unit, zero where undefined) and face areas.
struct Geometry {
  std::vector<Vec3d> normal;  // by handle index
  std::vector<double> area;   // by face handle index
};

Geometry geometry(const TriMesh& tri, const std::vector<Vec3>& points) {
  Geometry g{std::vector<Vec3d>(tri.n_vertices(), Vec3d(0, 0, 0)), std::vector<double>(tri.n_faces(), 0.0)};
  for (auto f : tri.faces()) {
    int c[3], k = 0;
    for (auto v : f.vertices()) c[k++] = v.idx();
    const Vec3d a = to_d(points[c[0]]);
    const Vec3d n = OpenMesh::cross(to_d(points[c[1]]) - a, to_d(points[c[2]]) - a);
    g.area[f.idx()] = 0.5 * n.norm();
    for (int i : c) g.normal[i] += n;
  }
  for (Vec3d& n : g.normal) {
    const double len = n.norm();
    n = len > 0 ? n / len : Vec3d(0, 0, 0);
  }
  return g;
}

// kappa_p: mean over the incident edges of |n_a - n_b| / |p_a - p_b| (exact
// 1/R on a sampled sphere of radius R), then half-step smoothing sweeps.
std::vector<double> edge_curvature(const TriMesh& tri, const std::vector<Vec3>& points, const Geometry& g,
                                   int sweeps) {
  const std::size_t n = tri.n_vertices();
  std::vector<double> sum(n, 0.0);
  std::vector<int> degree(n, 0);
  for (auto e : tri.edges()) {
    const int a = e.v0().idx(), b = e.v1().idx();
    const double len = (to_d(points[a]) - to_d(points[b])).norm();
    const double k = len > 0 ? (g.normal[a] - g.normal[b]).norm() / len : 0.0;
    sum[a] += k;
    sum[b] += k;
    ++degree[a];
    ++degree[b];
  }
  std::vector<double> kappa(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) kappa[v] = degree[v] > 0 ? sum[v] / degree[v] : 0.0;
  for (int s = 0; s < sweeps; ++s) {
    std::vector<double> ring(n, 0.0);
    for (auto e : tri.edges()) {
      ring[e.v0().idx()] += kappa[e.v1().idx()];
      ring[e.v1().idx()] += kappa[e.v0().idx()];
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (degree[v] > 0) kappa[v] = 0.5 * (kappa[v] + ring[v] / degree[v]);
    }
  }
  return kappa;
}

double largest_side(const std::vector<Vec3>& points, const TriMesh& tri) {
  Vec3d lo(INFINITY, INFINITY, INFINITY), hi(-INFINITY, -INFINITY, -INFINITY);
  for (auto v : tri.vertices()) {
    lo.minimize(to_d(points[v.idx()]));
    hi.maximize(to_d(points[v.idx()]));
  }
  const Vec3d size = hi - lo;
  const double side = std::max({size[0], size[1], size[2]});
  return side > 0 ? side : 1.0;
}

// A per-vertex value's mean over each face's corners, by face handle index.
std::vector<double> face_means(const TriMesh& tri, const std::vector<double>& value) {
  std::vector<double> mean(tri.n_faces(), 0.0);
  for (auto f : tri.faces()) {
    double k = 0;
    for (auto v : f.vertices()) k += value[v.idx()] / 3.0;
    mean[f.idx()] = k;
  }
  return mean;
}

// Area-weighted mean of per-face values.
double area_mean(const TriMesh& tri, const std::vector<double>& face_value, const std::vector<double>& area) {
  double area_sum = 0, weighted = 0;
  for (auto f : tri.faces()) {
    area_sum += area[f.idx()];
    weighted += area[f.idx()] * face_value[f.idx()];
  }
  return area_sum > 0 ? weighted / area_sum : 0.0;
}

// The input-relative targets up to the scale c (h_p = c g_p), by handle index:
// the input's spacing, times ((kappa_p + floor) / (kappa_base_p + floor_base))^(-e).
std::vector<double> relative_shape(const Mesh& mesh, const std::vector<double>& kappa, double floor,
                                   const std::vector<double>& area, const InputSpacing& spacing,
                                   const SizingOptions& options) {
  const TriMesh& tri = mesh.tri();
  std::unordered_map<VertexId, float> length_of;
  for (std::size_t i = 0; i < spacing.ids.size(); ++i) length_of.emplace(spacing.ids[i], spacing.lengths[i]);
  const double mean_length = spacing.lengths.empty()
                                 ? 1.0
                                 : std::accumulate(spacing.lengths.begin(), spacing.lengths.end(), 0.0) /
                                       static_cast<double>(spacing.lengths.size());
  std::vector<Vec3> base_points(tri.n_vertices());
  for (auto v : tri.vertices()) base_points[v.idx()] = tri.point(v);
  const std::vector<double> base_kappa =
      edge_curvature(tri, base_points, geometry(tri, base_points), options.smoothing_sweeps);
  const double base_mean = area_mean(tri, face_means(tri, base_kappa), area);
  const double base_floor = base_mean > 0 ? options.curvature_floor * base_mean : floor;
  std::vector<double> shape(tri.n_vertices(), 1.0);
  for (auto v : remesh_detail::live_vertices(tri)) {
    const auto it = length_of.find(mesh.id(v));
    const double ratio = (kappa[v.idx()] + floor) / (base_kappa[v.idx()] + base_floor);
    shape[v.idx()] = (it != length_of.end() ? it->second : mean_length) * std::pow(ratio, -options.exponent);
  }
  return shape;
}

}  // namespace

InputSpacing input_spacing(const Mesh& input) {
  const TriMesh& tri = input.tri();
  InputSpacing spacing;
  for (auto v : remesh_detail::live_vertices(tri)) {
    double sum = 0;
    int neighbours = 0;
    for (auto w : tri.vv_range(v)) sum += (tri.point(v) - tri.point(w)).norm(), ++neighbours;
    spacing.ids.push_back(input.id(v));
    spacing.lengths.push_back(neighbours > 0 ? static_cast<float>(sum / neighbours) : 0.f);
  }
  return spacing;
}

void validate(const SizingOptions& o) {
  if (!(o.curvature_floor > 0.f && o.curvature_floor <= 100.f)) {
    throw ConfigError("sizing curvature_floor must be in (0, 100], got " + std::to_string(o.curvature_floor));
  }
  if (!(o.exponent >= 0.f && o.exponent <= 2.f)) {
    throw ConfigError("sizing exponent must be in [0, 2], got " + std::to_string(o.exponent));
  }
  if (o.smoothing_sweeps < 0 || o.smoothing_sweeps > 100) {
    throw ConfigError("sizing smoothing_sweeps must be in [0, 100], got " + std::to_string(o.smoothing_sweeps));
  }
  if (!(o.tolerance_degrees >= 0.f && o.tolerance_degrees <= 90.f)) {
    throw ConfigError("sizing tolerance_degrees must be in [0, 90] (0 = solve for the vertex count), got " +
                      std::to_string(o.tolerance_degrees));
  }
  if (!(o.activity_exponent >= 0.f && o.activity_exponent <= 2.f)) {
    throw ConfigError("sizing activity_exponent must be in [0, 2], got " + std::to_string(o.activity_exponent));
  }
  if (!(o.activity_max >= 1.f && o.activity_max <= 100.f)) {
    throw ConfigError("sizing activity_max must be in [1, 100], got " + std::to_string(o.activity_max));
  }
  if (!(o.persistence_min >= 0.f && o.persistence_min <= 1.f)) {
    throw ConfigError("sizing persistence_min must be in [0, 1], got " + std::to_string(o.persistence_min));
  }
  if (!(o.activity_decay >= 0.f && o.activity_decay < 1.f)) {
    throw ConfigError("sizing activity_decay must be in [0, 1), got " + std::to_string(o.activity_decay));
  }
  if (!(o.min_length >= 0.f && o.min_length < 1.f)) {
    throw ConfigError("sizing min_length must be in [0, 1) (a fraction of the bounding box), got " +
                      std::to_string(o.min_length));
  }
}

double SizingField::target_for(double kappa) const { return std::max(min_length, c / std::pow(kappa + floor, exponent)); }

namespace {

void require_rows(const std::vector<float>& values, std::size_t vertices, const char* what) {
  if (values.size() != vertices) {
    throw InputError(std::string("sizing ") + what + " has " + std::to_string(values.size()) + " rows, the mesh " +
                     std::to_string(vertices) + " vertices");
  }
}

// Per handle: how much shorter than curvature alone asks a vertex's target
// is, from its relative activity (1 everywhere without one).
std::vector<double> activity_factors(const TriMesh& tri, const std::vector<float>* activity,
                                     const SizingOptions& options) {
  std::vector<double> factor(tri.n_vertices(), 1.0);
  if (!activity || activity->empty() || options.activity_exponent == 0.f) return factor;
  const auto handles = remesh_detail::live_vertices(tri);
  require_rows(*activity, handles.size(), "activity");
  const double hi = options.activity_max, lo = 1.0 / hi;
  for (std::size_t row = 0; row < handles.size(); ++row) {
    const double a = std::isfinite((*activity)[row]) ? std::clamp<double>((*activity)[row], lo, hi) : 1.0;
    factor[handles[row].idx()] = std::pow(a, options.activity_exponent);
  }
  return factor;
}

// An isotropic mesh with edge length h has 2 / (sqrt(3) h^2) vertices per
// unit area; with h = c / (kappa + floor)^e the count is
// (2 / sqrt(3)) sum_f A_f (kappa_f + floor)^(2e) / c^2: c for a count.
double scale_for_count(double weighted_area, std::size_t target_vertices) {
  return std::sqrt(2.0 / std::sqrt(3.0) * weighted_area /
                   static_cast<double>(std::max<std::size_t>(1, target_vertices)));
}

// The input-relative rule: the same count equation with h_f = c g_f, g_f
// the corners' mean of the relative shape.
struct RelativeTargets {
  std::vector<double> shape;  // per handle, over the activity factor
  double c = 0;
};

RelativeTargets relative_targets(const Mesh& mesh, const std::vector<double>& kappa, double floor,
                                 const std::vector<double>& area, const InputSpacing& spacing,
                                 const SizingOptions& options, const std::vector<double>& factor,
                                 std::size_t target_vertices) {
  const TriMesh& tri = mesh.tri();
  RelativeTargets out;
  out.shape = relative_shape(mesh, kappa, floor, area, spacing, options);
  for (auto v : remesh_detail::live_vertices(tri)) out.shape[v.idx()] /= factor[v.idx()];
  const std::vector<double> face_shape = face_means(tri, out.shape);
  double inverse_squares = 0;
  for (auto f : tri.faces()) {
    const double g_f = face_shape[f.idx()];
    if (g_f > 0) inverse_squares += area[f.idx()] / (g_f * g_f);
  }
  out.c = scale_for_count(inverse_squares, target_vertices);
  return out;
}

}  // namespace

SizingField compute_sizing(const Mesh& mesh, const at::Tensor& positions, std::size_t target_vertices,
                           const SizingOptions& options, const InputSpacing* spacing, const SurfaceReading* reading) {
  validate(options);
  const TriMesh& tri = mesh.tri();
  const std::vector<Vec3> points = remesh_detail::positions_by_handle(tri, positions, "sizing positions");
  SizingField field;
  field.target_vertices = target_vertices;
  const auto handles = remesh_detail::live_vertices(tri);
  if (handles.empty()) return field;
  const Geometry g = geometry(tri, points);
  const std::vector<double> kappa = edge_curvature(tri, points, g, options.smoothing_sweeps);

  // Area-weighted mean curvature sets the floor; a face's curvature is its corners' mean.
  const std::vector<double> face_kappa = face_means(tri, kappa);
  const double mean_kappa = area_mean(tri, face_kappa, g.area);
  const double side = largest_side(points, tri);
  // No curvature anywhere (a plane): a floor of one over the box side.
  const double floor = mean_kappa > 0 ? options.curvature_floor * mean_kappa : 1.0 / side;

  const double e = options.exponent;
  const std::vector<double> factor = activity_factors(tri, reading ? &reading->activity : nullptr, options);
  const std::vector<double> face_factor = face_means(tri, factor);
  double weighted = 0;
  for (auto f : tri.faces()) {
    weighted +=
        g.area[f.idx()] * std::pow(face_kappa[f.idx()] + floor, 2.0 * e) * face_factor[f.idx()] * face_factor[f.idx()];
  }
  const double c = scale_for_count(weighted, target_vertices);
  const double min_length = options.min_length * side;
  field.c = c, field.floor = floor, field.exponent = e, field.min_length = min_length;
  const bool tolerance = options.tolerance_degrees > 0.f;
  const bool relative = !tolerance && options.input_relative && spacing;
  const RelativeTargets rel =
      relative ? relative_targets(mesh, kappa, floor, g.area, *spacing, options, factor, target_vertices)
               : RelativeTargets{};
  const bool gated = reading && !reading->persistence.empty() && options.persistence_min > 0.f;
  if (gated) require_rows(reading->persistence, handles.size(), "persistence");
  const double turn = options.tolerance_degrees * M_PI / 180.0;
  std::size_t row = 0;
  for (auto v : handles) {
    const bool settled = gated && reading->persistence[row++] < options.persistence_min;
    field.ids.push_back(mesh.id(v));
    field.curvature.push_back(static_cast<float>(kappa[v.idx()]));
    double h = 0;
    if (tolerance) {  // kappa = 0 (flat): an infinite target, never split
      h = std::max(min_length, turn / std::max(kappa[v.idx()] * factor[v.idx()], 1e-30));
    } else if (relative) {
      h = std::max(min_length, rel.c * rel.shape[v.idx()]);
    } else {
      h = std::max(min_length, c / (std::pow(kappa[v.idx()] + floor, e) * factor[v.idx()]));
    }
    field.target_length.push_back(static_cast<float>(h));
    if (gated) field.settled.push_back(settled ? 1 : 0);
  }
  return field;
}

}  // namespace r3m
