#include "r3m/mesh/stats.h"

#include <algorithm>
#include <vector>

namespace r3m {

std::size_t count_components(const TriMesh& tri) {
  std::vector<char> seen(tri.n_vertices(), 0);
  std::vector<TriMesh::VertexHandle> stack;
  std::size_t components = 0;
  for (auto seed : tri.vertices()) {
    if (seen[seed.idx()]) continue;
    ++components;
    seen[seed.idx()] = 1;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const auto v = stack.back();
      stack.pop_back();
      for (auto w : tri.vv_range(v)) {
        if (!seen[w.idx()]) {
          seen[w.idx()] = 1;
          stack.push_back(w);
        }
      }
    }
  }
  return components;
}

std::size_t count_boundary_loops(const TriMesh& tri) {
  std::vector<char> seen(tri.n_halfedges(), 0);
  std::size_t loops = 0;
  for (auto h : tri.halfedges()) {
    if (!tri.is_boundary(h) || seen[h.idx()]) continue;
    ++loops;
    // Boundary halfedges chain through next(); the walk returns to h.
    for (auto g = h; !seen[g.idx()]; g = tri.next_halfedge_handle(g)) seen[g.idx()] = 1;
  }
  return loops;
}

namespace {

EdgeLengthStats normalized_edge_lengths(const TriMesh& tri, float scale) {
  std::vector<double> lengths;
  lengths.reserve(tri.n_edges());
  for (auto e : tri.edges()) lengths.push_back(static_cast<double>(tri.calc_edge_length(e)) * scale);
  if (lengths.empty()) return {};
  const auto mid = lengths.begin() + static_cast<long>(lengths.size() / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  EdgeLengthStats stats;
  stats.median = *mid;
  const auto [lo, hi] = std::minmax_element(lengths.begin(), lengths.end());
  stats.min = *lo;
  stats.max = *hi;
  return stats;
}

}  // namespace

MeshStats compute_stats(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  MeshStats s;
  for ([[maybe_unused]] auto v : tri.vertices()) ++s.vertices;
  for ([[maybe_unused]] auto f : tri.faces()) ++s.faces;
  for ([[maybe_unused]] auto e : tri.edges()) ++s.edges;
  s.components = count_components(tri);
  s.boundary_loops = count_boundary_loops(tri);
  s.euler = static_cast<long>(s.vertices) - static_cast<long>(s.edges) + static_cast<long>(s.faces);
  s.genus = (2 * static_cast<long>(s.components) - s.euler - static_cast<long>(s.boundary_loops)) / 2;
  s.manifold = std::all_of(tri.vertices().begin(), tri.vertices().end(), [&](auto v) { return tri.is_manifold(v); });
  s.bbox = bounding_box(mesh);
  s.edge_length = normalized_edge_lengths(tri, unit_box_transform(mesh).scale);
  return s;
}

}  // namespace r3m
