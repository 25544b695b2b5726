#include "r3m/remesh/continuation.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "r3m/mesh/mesh_tensors.h"

namespace r3m {

PositionsById positions_by_id(const Mesh& base, const at::Tensor& stylized) {
  PositionsById out;
  const at::Tensor s = stylized.contiguous();
  const float* p = s.data_ptr<float>();
  int64_t row = 0;
  for (auto v : base.tri().vertices()) {
    out.of.emplace(base.id(v), std::make_pair(base.tri().point(v), Vec3(p[3 * row], p[3 * row + 1], p[3 * row + 2])));
    ++row;
  }
  return out;
}

namespace {

// How much of a split vertex's move may leave the base surface: 0 where its
// faces are coplanar, rising to 1 at a 5-degree bend. On a flat face a move
// along the normal only bakes today's (untrained) displacement into the base
// geometry, and the bump stays when the field moves on (a flat-faceted mesh
// lost normal consistency with full moves); where the base bends the normal
// part is what lands the vertex on the surface (tangential moves alone left
// a curved mesh further from its target).
float normal_share(const TriMesh& tri, TriMesh::VertexHandle v) {
  constexpr double kFullBendDegrees = 5.0;
  std::vector<OpenMesh::Vec3d> normals;
  for (auto f : tri.vf_range(v)) {
    OpenMesh::Vec3d c[3];
    int k = 0;
    for (auto x : tri.fv_range(f)) {
      const Vec3 p = tri.point(x);
      c[k++] = OpenMesh::Vec3d(p[0], p[1], p[2]);
    }
    const OpenMesh::Vec3d n = OpenMesh::cross(c[1] - c[0], c[2] - c[0]);
    if (n.norm() > 0) normals.push_back(n / n.norm());
  }
  double smallest_cos = 1.0;
  for (const auto& a : normals) {
    for (const auto& b : normals) smallest_cos = std::min(smallest_cos, OpenMesh::dot(a, b));
  }
  const double bend = std::acos(std::clamp(smallest_cos, -1.0, 1.0)) * 180.0 / M_PI;
  return static_cast<float>(std::min(1.0, bend / kFullBendDegrees));
}

}  // namespace

// A split vertex sits at its parents' base midpoint (plus the pass's
// tangential relocation), but the style field between two vertices was never
// trained there: on a coarse mesh its displacement can land anywhere, and the
// stylized surface grows a spike where it should gain a vertex. Three
// fixed-point steps move the new base vertex so that it lands where the
// surface already was: the parents' stylized midpoint plus the same offset.
void continue_stylized_surface(Mesh& base, const RemeshReport& report, const PositionsById& before,
                               const StylizeAt& stylize_at) {
  std::unordered_map<VertexId, std::pair<int64_t, TriMesh::VertexHandle>> row_of;
  int64_t row = 0;
  for (auto v : base.tri().vertices()) row_of.emplace(base.id(v), std::make_pair(row++, v));
  std::vector<int64_t> rows;
  std::vector<float> goal, share, line;
  for (const SplitRecord& split : report.splits) {
    const auto a = before.of.find(split.parents[0]), b = before.of.find(split.parents[1]);
    const auto r = row_of.find(split.id);
    if (a == before.of.end() || b == before.of.end() || r == row_of.end()) continue;
    const Vec3 offset = split.position - (a->second.first + b->second.first) * 0.5f;
    const Vec3 g = (a->second.second + b->second.second) * 0.5f + offset;
    rows.push_back(r->second.first);
    goal.insert(goal.end(), {g[0], g[1], g[2]});
    // A crease's new vertex moves along the crease only: off it, the flat
    // sides would bend and the crease would no longer be one.
    Vec3 along = b->second.first - a->second.first;
    along.normalize_cond();  // parents of a split are never closer than min_edge_length
    share.push_back(split.on_crease ? 0.f : normal_share(base.tri(), r->second.second));
    line.insert(line.end(), {along[0], along[1], along[2], split.on_crease ? 1.f : 0.f});
  }
  if (rows.empty()) return;
  const at::Tensor index = at::tensor(rows, at::kLong);
  const at::Tensor target = at::tensor(goal, at::kFloat).view({-1, 3});
  const at::Tensor normal_weight = at::tensor(share, at::kFloat).view({-1, 1});
  const at::Tensor lines = at::tensor(line, at::kFloat).view({-1, 4});
  const at::Tensor crease_dir = lines.slice(1, 0, 3), on_crease = lines.slice(1, 3, 4);
  MeshTensors t = to_tensors(base);
  const at::Tensor normal = vertex_normals(t.vertices, t.faces).index_select(0, index);
  for (int step = 0; step < 3; ++step) {
    // The field at the split vertices only, the most of a first pass's time
    // otherwise: the NSF is per point, and the normals come from the whole mesh.
    const at::Tensor moved = t.vertices.index_select(0, index);
    const at::Tensor styled = stylize_at(moved, vertex_normals(t.vertices, t.faces).index_select(0, index));
    const at::Tensor move = target - styled;
    const at::Tensor along_normal = normal * (move * normal).sum(1, true);
    const at::Tensor free_move = move - (1 - normal_weight) * along_normal;
    const at::Tensor crease_move = crease_dir * (move * crease_dir).sum(1, true);
    t.vertices.index_add_(0, index, at::lerp(free_move, crease_move, on_crease));
  }
  set_positions(base, t.vertices);
}

}  // namespace r3m
