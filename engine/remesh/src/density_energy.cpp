#include "r3m/remesh/density_energy.h"

#include <ATen/ATen.h>

#include <string>
#include <unordered_map>

#include "detail.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace {

using remesh_detail::shape_of;

void require_positions(const at::Tensor& positions) {
  if (!positions.defined() || positions.dim() != 2 || positions.size(1) != 3 ||
      !at::isFloatingType(positions.scalar_type())) {
    throw InputError("positions must be float32 or float64 [N,3], got " + shape_of(positions));
  }
}

void require_edges(const at::Tensor& edges, int64_t n) {
  if (!edges.defined() || edges.dim() != 2 || edges.size(1) != 2 || edges.scalar_type() != at::kLong) {
    throw InputError("edges must be int64 [E,2], got " + shape_of(edges));
  }
  if (edges.numel() > 0 && (edges.min().item<int64_t>() < 0 || edges.max().item<int64_t>() >= n)) {
    throw InputError("edges reference rows outside [0, " + std::to_string(n) +
                     "); build them with edge_rows() of the same mesh");
  }
}

}  // namespace

at::Tensor edge_rows(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  std::vector<int64_t> row_of(tri.n_vertices(), -1);
  int64_t row = 0;
  for (auto v : tri.vertices()) row_of[v.idx()] = row++;
  std::vector<int64_t> pairs;
  pairs.reserve(2 * tri.n_edges());
  for (auto e : tri.edges()) {
    pairs.push_back(row_of[e.v0().idx()]);
    pairs.push_back(row_of[e.v1().idx()]);
  }
  return at::tensor(pairs, at::kLong).view({-1, 2});
}

at::Tensor one_ring_mean_length(const at::Tensor& positions, const at::Tensor& edges) {
  require_positions(positions);
  require_edges(edges, positions.size(0));
  const at::Tensor from = edges.select(1, 0), to = edges.select(1, 1);
  const at::Tensor lengths = (positions.index_select(0, from) - positions.index_select(0, to)).norm(2, {1});
  const at::Tensor zeros = at::zeros({positions.size(0)}, positions.options());
  const at::Tensor sum = zeros.index_add(0, from, lengths).index_add(0, to, lengths);
  const at::Tensor ones = at::ones({edges.size(0)}, positions.options());
  const at::Tensor degree = zeros.index_add(0, from, ones).index_add(0, to, ones);
  return sum / degree.clamp_min(1.0);
}

MatchedTargets match_targets(const at::Tensor& ids, const TargetLengths& prior) {
  if (!ids.defined() || ids.dim() != 1 || ids.scalar_type() != at::kLong) {
    throw InputError("ids must be int64 [N], got " + shape_of(ids));
  }
  if (prior.ids.size() != prior.lengths.size()) {
    throw InputError("target lengths have " + std::to_string(prior.ids.size()) + " ids but " +
                     std::to_string(prior.lengths.size()) + " lengths");
  }
  std::unordered_map<int64_t, float> target_of;
  target_of.reserve(prior.ids.size());
  for (std::size_t i = 0; i < prior.ids.size(); ++i) target_of.emplace(static_cast<int64_t>(prior.ids[i]), prior.lengths[i]);
  const at::Tensor id = ids.contiguous();
  const int64_t* data = id.data_ptr<int64_t>();
  std::vector<int64_t> rows;
  std::vector<float> targets;
  for (int64_t r = 0; r < id.size(0); ++r) {
    const auto it = target_of.find(data[r]);
    if (it == target_of.end()) continue;
    rows.push_back(r);
    targets.push_back(it->second);
  }
  return {at::tensor(rows, at::kLong), at::tensor(targets, at::kFloat)};
}

at::Tensor adaptive_density_energy(const at::Tensor& positions, const at::Tensor& edges, const MatchedTargets& matched,
                                   float weight, bool paper_norm) {
  const at::Tensor l = one_ring_mean_length(positions, edges);
  if (!matched.rows.defined() || matched.rows.numel() == 0) {
    // Connected to `positions` so that backward() runs and yields zeros.
    return (positions * 0).sum();
  }
  if (matched.rows.max().item<int64_t>() >= positions.size(0)) {
    throw InputError("matched targets reference row " + std::to_string(matched.rows.max().item<int64_t>()) +
                     " but positions has " + std::to_string(positions.size(0)) +
                     " rows; match the targets again after a remesh");
  }
  const at::Tensor target = matched.targets.to(positions.scalar_type()).clamp_min(1e-12);
  if (paper_norm) {
    const at::Tensor error = l.index_select(0, matched.rows) - target;
    return (error.pow(2).sum() + 1e-24).sqrt() / static_cast<double>(matched.rows.numel()) * static_cast<double>(weight);
  }
  const at::Tensor relative = (l.index_select(0, matched.rows) - target) / target;
  // sqrt(mean + tiny): finite gradient even when every length is on target.
  return (relative.pow(2).mean() + 1e-12).sqrt() * static_cast<double>(weight);
}

at::Tensor tangential_only(const at::Tensor& positions, const at::Tensor& normals) {
  require_positions(positions);
  if (!normals.defined() || !normals.sizes().equals(positions.sizes())) {
    throw InputError("normals must match positions " + shape_of(positions) + ", got " + shape_of(normals));
  }
  const at::Tensor n = normals.detach().to(positions.scalar_type());
  const at::Tensor moved = positions - positions.detach();  // zero in value, identity in gradient
  return positions.detach() + moved - n * (moved * n).sum(1, true);
}

}  // namespace r3m
