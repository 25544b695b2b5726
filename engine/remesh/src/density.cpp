#include "r3m/remesh/density.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "detail.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace remesh_detail {

std::vector<TriMesh::VertexHandle> live_vertices(const TriMesh& tri) {
  std::vector<TriMesh::VertexHandle> out;
  out.reserve(tri.n_vertices());
  for (auto v : tri.vertices()) out.push_back(v);
  return out;
}

std::string shape_of(const at::Tensor& t) {
  if (!t.defined()) return "an undefined tensor";
  std::string out = "[";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? "," : "") + std::to_string(t.size(d));
  return out + "] " + std::string(c10::toString(t.scalar_type()));
}

namespace {

bool finite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

}  // namespace

std::vector<Vec3> positions_by_handle(const TriMesh& tri, const at::Tensor& positions, const char* what) {
  if (!positions.defined() || positions.dim() != 2 || positions.size(1) != 3 ||
      positions.scalar_type() != at::kFloat) {
    throw InputError(std::string(what) + " must be float32 [N,3], got " + shape_of(positions));
  }
  const auto handles = live_vertices(tri);
  if (static_cast<std::size_t>(positions.size(0)) != handles.size()) {
    throw InputError(std::string(what) + " has " + std::to_string(positions.size(0)) + " rows but the mesh has " +
                     std::to_string(handles.size()) + " vertices; pass positions in to_tensors(mesh) row order");
  }
  const at::Tensor p = positions.contiguous();
  const float* data = p.data_ptr<float>();
  std::vector<Vec3> out(tri.n_vertices(), Vec3(0.f, 0.f, 0.f));
  for (std::size_t i = 0; i < handles.size(); ++i) {
    const Vec3 q(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
    if (!finite(q)) {
      throw NonFiniteError(std::string(what) + " row " + std::to_string(i) +
                           " is not finite (NaN or inf); fix the positions before remeshing");
    }
    out[handles[i].idx()] = q;
  }
  return out;
}

void require_finite_points(const TriMesh& tri, const char* what) {
  for (auto v : tri.vertices()) {
    if (!finite(tri.point(v))) {
      throw NonFiniteError(std::string(what) + " vertex " + std::to_string(v.idx()) +
                           " has a NaN or infinite coordinate; fix the mesh before remeshing");
    }
  }
}

}  // namespace remesh_detail

namespace {

using Vec3d = OpenMesh::Vec3d;

Vec3d to_double(const Vec3& p) { return Vec3d(p[0], p[1], p[2]); }

// Per-vertex sums over the edges, gathered in one sweep over the edge array
// (faster than per-vertex circulators at 200k vertices).
struct RingSums {
  std::vector<double> length_sum;  // sum of incident edge lengths
  std::vector<int> degree;         // number of incident edges
  std::vector<Vec3d> neighbour_sum;
  std::vector<Vec3d> boundary_neighbour_sum;  // over incident boundary edges only
  std::vector<int> boundary_degree;
  std::vector<Vec3d> normal;  // area-weighted vertex normal (unnormalized)
};

RingSums ring_sums(const TriMesh& tri, const std::vector<Vec3>& points) {
  const std::size_t n = tri.n_vertices();
  RingSums s{std::vector<double>(n, 0.0), std::vector<int>(n, 0), std::vector<Vec3d>(n, Vec3d(0, 0, 0)),
             std::vector<Vec3d>(n, Vec3d(0, 0, 0)), std::vector<int>(n, 0), std::vector<Vec3d>(n, Vec3d(0, 0, 0))};
  for (auto e : tri.edges()) {
    const int a = e.v0().idx(), b = e.v1().idx();
    const Vec3d pa = to_double(points[a]), pb = to_double(points[b]);
    const double len = (pa - pb).norm();
    s.length_sum[a] += len;
    s.length_sum[b] += len;
    ++s.degree[a];
    ++s.degree[b];
    s.neighbour_sum[a] += pb;
    s.neighbour_sum[b] += pa;
    if (e.is_boundary()) {
      s.boundary_neighbour_sum[a] += pb;
      s.boundary_neighbour_sum[b] += pa;
      ++s.boundary_degree[a];
      ++s.boundary_degree[b];
    }
  }
  for (auto f : tri.faces()) {
    int corner[3], k = 0;
    for (auto v : f.vertices()) corner[k++] = v.idx();
    const Vec3d a = to_double(points[corner[0]]);
    const Vec3d area_normal = OpenMesh::cross(to_double(points[corner[1]]) - a, to_double(points[corner[2]]) - a);
    for (int c : corner) s.normal[c] += area_normal;
  }
  return s;
}

// Uniform-Laplacian norm. A boundary vertex uses its two boundary neighbours
// only: its full one-ring is one-sided, so the plain Laplacian would call every
// boundary "curved" and split it forever; along the boundary it measures the
// boundary curve's own bending instead.
double laplacian_norm(const RingSums& s, int v, const Vec3d& p, bool normal_component) {
  if (s.boundary_degree[v] > 0) return (p - s.boundary_neighbour_sum[v] / s.boundary_degree[v]).norm();
  if (s.degree[v] == 0) return 0.0;
  const Vec3d laplacian = p - s.neighbour_sum[v] / s.degree[v];
  if (!normal_component) return laplacian.norm();
  const double n = s.normal[v].norm();
  return n > 0.0 ? std::abs(OpenMesh::dot(laplacian, s.normal[v])) / n : laplacian.norm();
}

// One sweep: c_p <- (c_p + mean of c over the one-ring) / 2. The plain
// one-ring mean would flatten a coarse mesh (an 8-vertex cube) to a constant
// in two sweeps; the half step keeps a feature's peak while spreading it.
std::vector<double> smooth_once(const TriMesh& tri, const std::vector<double>& c, const RingSums& s) {
  std::vector<double> sum(c.size(), 0.0);
  for (auto e : tri.edges()) {
    const int a = e.v0().idx(), b = e.v1().idx();
    sum[a] += c[b];
    sum[b] += c[a];
  }
  for (std::size_t v = 0; v < sum.size(); ++v) {
    sum[v] = s.degree[v] > 0 ? 0.5 * (c[v] + sum[v] / s.degree[v]) : c[v];
  }
  return sum;
}

}  // namespace

void validate(const DensityOptions& options) {
  if (options.smoothing_sweeps < 0 || options.smoothing_sweeps > 100) {
    throw ConfigError("density smoothing_sweeps must be in [0, 100], got " +
                      std::to_string(options.smoothing_sweeps));
  }
  if (!(options.kappa_min > 0.f && options.kappa_min <= 1.f)) {
    throw ConfigError("density kappa_min must be in (0, 1], got " + std::to_string(options.kappa_min) +
                      "; 0.25 is the documented default");
  }
}

DensityField compute_density(const Mesh& mesh, const at::Tensor& positions, const DensityOptions& options) {
  validate(options);
  const TriMesh& tri = mesh.tri();
  const std::vector<Vec3> points = remesh_detail::positions_by_handle(tri, positions, "density positions");
  const RingSums sums = ring_sums(tri, points);
  std::vector<double> c(tri.n_vertices(), 0.0);
  for (auto v : tri.vertices()) c[v.idx()] = laplacian_norm(sums, v.idx(), to_double(points[v.idx()]), options.normal_component);
  for (int sweep = 0; sweep < options.smoothing_sweeps; ++sweep) c = smooth_once(tri, c, sums);

  DensityField field;
  const auto handles = remesh_detail::live_vertices(tri);
  double c_sum = 0.0, l_sum = 0.0;
  for (auto v : handles) {
    const int i = v.idx();
    const double l = sums.degree[i] > 0 ? sums.length_sum[i] / sums.degree[i] : 0.0;
    field.ids.push_back(mesh.id(v));
    field.mean_length.push_back(static_cast<float>(l));
    field.curvature.push_back(static_cast<float>(c[i]));
    c_sum += c[i];
    l_sum += l;
  }
  if (handles.empty()) return field;
  const double n = static_cast<double>(handles.size());
  const double c_mean = c_sum / n;
  field.mean_of_mean_lengths = static_cast<float>(l_sum / n);
  double k_sum = 0.0;
  for (float ci : field.curvature) {
    // A mesh with no curvature anywhere has no complexity contrast: K = 1.
    const double k = c_mean > 0.0 ? ci / c_mean : 1.0;
    field.complexity.push_back(static_cast<float>(k));
    k_sum += k;
  }
  const double k_bar = k_sum / n;
  field.mean_complexity = static_cast<float>(k_bar);
  for (float k : field.complexity) {
    field.ratio.push_back(k > 0.f ? static_cast<float>(k_bar / k) : std::numeric_limits<float>::infinity());
  }
  return field;
}

TargetLengths target_lengths(const DensityField& prior, float kappa_min) {
  if (!(kappa_min > 0.f && kappa_min <= 1.f)) {
    throw ConfigError("kappa_min must be in (0, 1], got " + std::to_string(kappa_min));
  }
  TargetLengths out;
  out.ids = prior.ids;
  out.lengths.reserve(prior.ids.size());
  for (std::size_t i = 0; i < prior.ids.size(); ++i) {
    const float scale = std::min(std::max(prior.ratio[i], kappa_min), 1.f);
    out.lengths.push_back(prior.mean_length[i] * scale);
  }
  return out;
}

}  // namespace r3m
