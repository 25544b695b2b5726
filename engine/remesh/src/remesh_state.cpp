#include "r3m/remesh/remesh_state.h"

#include <ATen/ATen.h>

#include <cmath>
#include <unordered_map>

#include "detail.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace {

// One third of each face's area to each of its corners, by handle index.
std::vector<double> vertex_areas(const TriMesh& tri, const std::vector<Vec3>& points) {
  std::vector<double> area(tri.n_vertices(), 0.0);
  for (auto f : tri.faces()) {
    int c[3], k = 0;
    for (auto v : f.vertices()) c[k++] = v.idx();
    const auto a = remesh_detail::to_d(points[c[0]]);
    const double third = OpenMesh::cross(remesh_detail::to_d(points[c[1]]) - a, remesh_detail::to_d(points[c[2]]) - a)
                             .norm() / 6.0;
    for (int i : c) area[i] += third;
  }
  return area;
}

// Half-step one-ring smoothing, as the sizing field's curvature gets.
void smooth(const TriMesh& tri, std::vector<double>& value, int sweeps) {
  for (int s = 0; s < sweeps; ++s) {
    std::vector<double> next = value;
    for (auto v : tri.vertices()) {
      double sum = 0;
      int n = 0;
      for (auto w : tri.vv_range(v)) sum += value[w.idx()], ++n;
      if (n > 0) next[v.idx()] = 0.5 * (value[v.idx()] + sum / n);
    }
    value.swap(next);
  }
}

// Each split vertex gets its parents' mean moments (parents may be earlier splits of the same pass).
void carry_over(SurfacePush& push, const RemeshReport& report) {
  if (!push.ids.defined() || report.splits.empty()) return;
  const int64_t n = push.ids.size(0);
  std::vector<int64_t> ids(push.ids.data_ptr<int64_t>(), push.ids.data_ptr<int64_t>() + n);
  std::vector<float> first(push.first.data_ptr<float>(), push.first.data_ptr<float>() + 3 * n);
  std::vector<float> second(push.second.data_ptr<float>(), push.second.data_ptr<float>() + n);
  std::unordered_map<VertexId, std::size_t> row_of;
  for (std::size_t i = 0; i < ids.size(); ++i) row_of.emplace(static_cast<VertexId>(ids[i]), i);
  for (const SplitRecord& s : report.splits) {
    const auto a = row_of.find(s.parents[0]), b = row_of.find(s.parents[1]);
    if (a == row_of.end() || b == row_of.end()) continue;
    const std::size_t ra = a->second, rb = b->second;
    for (int k = 0; k < 3; ++k) first.push_back(0.5f * (first[3 * ra + k] + first[3 * rb + k]));
    second.push_back(0.5f * (second[ra] + second[rb]));
    row_of.emplace(s.id, ids.size());
    ids.push_back(static_cast<int64_t>(s.id));
  }
  const auto rows = static_cast<int64_t>(ids.size());
  push.ids = at::tensor(ids, at::kLong);
  push.first = at::tensor(first, at::kFloat).view({rows, 3});
  push.second = at::tensor(second, at::kFloat);
}

}  // namespace

SurfaceReading read_surface(const Mesh& mesh, const at::Tensor& positions, const SurfacePush& push, int sweeps) {
  if (!push.ids.defined() || push.ids.numel() == 0) return {};
  const TriMesh& tri = mesh.tri();
  const std::vector<Vec3> points = remesh_detail::positions_by_handle(tri, positions, "activity positions");
  const std::vector<double> area = vertex_areas(tri, points);
  std::unordered_map<VertexId, int64_t> row_of;
  const int64_t* ids = push.ids.data_ptr<int64_t>();
  for (int64_t i = 0; i < push.ids.numel(); ++i) row_of.emplace(static_cast<VertexId>(ids[i]), i);
  const float* first = push.first.data_ptr<float>();
  const float* second = push.second.data_ptr<float>();
  const auto handles = remesh_detail::live_vertices(tri);
  // The area-weighted mean of rms / sqrt(area) is sum(rms sqrt(area)) / sum(area).
  std::vector<double> activity(tri.n_vertices(), -1.0), persistence(tri.n_vertices(), 1.0);
  double weighted = 0, area_sum = 0;
  for (auto v : handles) {
    const auto it = row_of.find(mesh.id(v));
    const double a = area[v.idx()];
    if (it == row_of.end() || !(a > 0)) continue;
    const double rms = std::sqrt(std::max(0.f, second[it->second]));
    const float* m = first + 3 * it->second;
    const double mean = std::sqrt(double(m[0]) * m[0] + double(m[1]) * m[1] + double(m[2]) * m[2]);
    activity[v.idx()] = rms / std::sqrt(a);
    persistence[v.idx()] = rms > 0 ? std::min(1.0, mean / rms) : 0.0;
    weighted += rms * std::sqrt(a);
    area_sum += a;
  }
  if (!(weighted > 0) || !(area_sum > 0) || !std::isfinite(weighted)) return {};
  const double mean = weighted / area_sum;
  for (auto v : handles) activity[v.idx()] = activity[v.idx()] < 0 ? 1.0 : activity[v.idx()] / mean;
  smooth(tri, activity, sweeps);
  smooth(tri, persistence, sweeps);
  SurfaceReading out;
  for (auto v : handles) {
    out.activity.push_back(static_cast<float>(activity[v.idx()]));
    out.persistence.push_back(static_cast<float>(persistence[v.idx()]));
  }
  return out;
}

RemeshState::RemeshState(const Mesh& input, float crease_degrees)
    : input_vertices(input.n_vertices()),
      input_edges(input.n_edges()),
      first_added_id(input.next_id()),
      creases(find_creases(input, crease_degrees)),
      spacing(input_spacing(input)) {}

RemeshReport RemeshState::pass(Mesh& base, const at::Tensor& stylized, const RemeshOptions& options) {
  SurfaceReading reading;
  if (options.sizing_rule == SizingRule::kTargetLength) {
    reading = read_surface(base, stylized, push, options.sizing.smoothing_sweeps);
    reading.first_added_id = first_added_id;
  }
  // Where the loss pushes nowhere (a target the mesh already matches: zero
  // gradient), no vertex would serve it: the pass splits nothing.
  RemeshOptions o = options;
  if (o.sizing_rule == SizingRule::kTargetLength && push.second.defined() && !(push.second.sum().item<float>() > 0.f)) {
    o.split = false;
  }
  RemeshReport report = remesh(base, stylized, o, input_vertices, input_edges, &creases, &spacing, &reading);
  carry_over(prior, report);
  carry_over(creases, report);
  carry_over(spacing, report);
  carry_over(push, report);
  return report;
}

void RemeshState::observe(const at::Tensor& ids, const at::Tensor& gradient, float decay) {
  if (!(decay >= 0.f && decay < 1.f)) throw ConfigError("activity decay must be in [0, 1), got " + std::to_string(decay));
  if (ids.dim() != 1 || gradient.dim() != 2 || gradient.size(0) != ids.size(0) || gradient.size(1) != 3) {
    throw InputError("observe needs [n] ids and an [n,3] gradient, got " + remesh_detail::shape_of(ids) + " and " +
                     remesh_detail::shape_of(gradient));
  }
  const at::Tensor g = gradient.detach().to(at::kFloat).contiguous();
  const at::Tensor squared = (g * g).sum(1);
  if (push.ids.defined() && push.ids.size(0) == ids.size(0) && at::equal(push.ids, ids)) {
    push.first.mul_(decay).add_(g, 1.0 - decay);
    push.second.mul_(decay).add_(squared, 1.0 - decay);
    return;
  }
  // Rows changed (a pass, a resume): match by id; new ids start at this gradient.
  at::Tensor first = g.clone(), second = squared.clone();
  if (push.ids.defined()) {
    std::unordered_map<VertexId, int64_t> old_row;
    const int64_t* old_ids = push.ids.data_ptr<int64_t>();
    for (int64_t i = 0; i < push.ids.numel(); ++i) old_row.emplace(static_cast<VertexId>(old_ids[i]), i);
    const at::Tensor id = ids.to(at::kLong).contiguous();
    std::vector<int64_t> from, to;
    for (int64_t i = 0; i < id.numel(); ++i) {
      const auto it = old_row.find(static_cast<VertexId>(id.data_ptr<int64_t>()[i]));
      if (it != old_row.end()) from.push_back(it->second), to.push_back(i);
    }
    const at::Tensor f = at::tensor(from, at::kLong), t = at::tensor(to, at::kLong);
    first.index_copy_(0, t, push.first.index_select(0, f) * decay + g.index_select(0, t) * (1.0 - decay));
    second.index_copy_(0, t, push.second.index_select(0, f) * decay + squared.index_select(0, t) * (1.0 - decay));
  }
  push = {ids.to(at::kLong).contiguous().clone(), first, second};
}

void RemeshState::refresh_prior(const Mesh& base, const at::Tensor& stylized, const DensityOptions& options) {
  prior = target_lengths(compute_density(base, stylized, options), options.kappa_min);
  has_prior = true;
}

}  // namespace r3m
