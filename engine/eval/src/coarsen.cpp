#include "r3m/eval/coarsen.h"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <unordered_set>
#include <vector>

#include "r3m/core/errors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/mesh/primitives.h"

namespace r3m {

namespace {

// The live part of `tri` as a fresh mesh (ids 0..n-1 in handle order).
Mesh compact_copy(const TriMesh& tri) {
  std::vector<int> row_of(tri.n_vertices(), -1);
  std::vector<Vec3> positions;
  for (auto v : tri.vertices()) {
    row_of[v.idx()] = static_cast<int>(positions.size());
    positions.push_back(tri.point(v));
  }
  std::vector<std::array<int, 3>> faces;
  for (auto f : tri.faces()) {
    std::array<int, 3> corners{};
    int k = 0;
    for (auto v : f.vertices()) corners[k++] = row_of[v.idx()];
    faces.push_back(corners);
  }
  return Mesh::from_arrays(positions, faces);
}

// Quadric decimation of `tri` to `target_vertices` (locked vertices stay), compacted.
Mesh quadric_decimated(TriMesh& tri, std::size_t target_vertices) {
  OpenMesh::Decimater::DecimaterT<TriMesh> decimater(tri);
  OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.initialize();
  decimater.decimate_to(target_vertices);
  tri.garbage_collection();
  return compact_copy(tri);
}

}  // namespace

Mesh decimate(const Mesh& mesh, std::size_t target_vertices) {
  if (target_vertices < 4) {
    throw InputError("decimation target must be at least 4 vertices, got " + std::to_string(target_vertices));
  }
  if (mesh.n_faces() == 0) throw InputError("cannot decimate a mesh without faces");
  if (mesh.n_vertices() <= target_vertices) return compact_copy(mesh.tri());
  TriMesh tri = mesh.tri();
  return quadric_decimated(tri, target_vertices);
}

Mesh decimate_unevenly(const Mesh& mesh, std::size_t uniform_vertices, std::size_t final_vertices) {
  if (final_vertices > uniform_vertices) {
    throw InputError("uneven decimation: the final count (" + std::to_string(final_vertices) +
                     ") must not exceed the uniform one (" + std::to_string(uniform_vertices) + ")");
  }
  const Mesh uniform = decimate(mesh, uniform_vertices);
  if (uniform.n_vertices() <= final_vertices) return uniform;
  TriMesh tri = uniform.tri();
  const BoundingBox box = bounding_box(uniform);
  const float centre = 0.5f * (box.min[0] + box.max[0]);
  tri.request_vertex_status();
  // The Decimater never removes a locked vertex (it may still collapse an
  // unlocked one into it), so the half below the centre keeps its density.
  for (auto v : tri.vertices()) tri.status(v).set_locked(tri.point(v)[0] < centre);
  return quadric_decimated(tri, final_vertices);
}

Mesh bumpy_sphere(int level, int bumps, float height, float width) {
  if (!(width > 0.f)) throw ConfigError("bumpy sphere: bump width must be > 0 radians, got " + std::to_string(width));
  Mesh sphere = make_icosphere(level, 0.5f);  // validates the level
  // Bump centres: a Fibonacci spiral over the hemisphere x > 0 (x = cos of
  // the polar angle from +x, uniform in x for equal areas).
  std::vector<Vec3> centres;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < bumps; ++i) {
    const double x = 1.0 - (i + 0.5) / bumps * 0.85;  // keep the bumps off the equator x = 0
    const double r = std::sqrt(1.0 - x * x), phi = golden * i;
    centres.emplace_back(static_cast<float>(x), static_cast<float>(r * std::cos(phi)),
                         static_cast<float>(r * std::sin(phi)));
  }
  TriMesh& tri = sphere.tri();
  for (auto v : tri.vertices()) {
    const Vec3 u = tri.point(v).normalized();
    double lift = 0;
    for (const Vec3& c : centres) {
      const double angle = std::acos(std::clamp(static_cast<double>(OpenMesh::dot(u, c)), -1.0, 1.0));
      if (angle < width) lift += 0.5 * (1.0 + std::cos(M_PI * angle / width));  // smooth cap, zero slope at its rim
    }
    tri.set_point(v, u * static_cast<float>(0.5 * (1.0 + height * lift)));
  }
  return sphere;
}

double added_share_on_detailed_half(const Mesh& start, const Mesh& result, float from_x) {
  std::unordered_set<VertexId> before;
  for (auto v : start.tri().vertices()) before.insert(start.id(v));
  std::size_t added = 0, detailed = 0;
  for (auto v : result.tri().vertices()) {
    if (before.count(result.id(v))) continue;
    ++added;
    detailed += result.tri().point(v)[0] > from_x;
  }
  return added > 0 ? static_cast<double>(detailed) / static_cast<double>(added) : 0.0;
}

Mesh subdivide_midpoint(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  std::vector<int> row_of(tri.n_vertices(), -1);
  std::vector<Vec3> positions;
  for (auto v : tri.vertices()) {
    row_of[v.idx()] = static_cast<int>(positions.size());
    positions.push_back(tri.point(v));
  }
  std::vector<int> midpoint_of(tri.n_edges(), -1);
  for (auto e : tri.edges()) {
    midpoint_of[e.idx()] = static_cast<int>(positions.size());
    positions.push_back((tri.point(e.v0()) + tri.point(e.v1())) * 0.5f);
  }
  std::vector<std::array<int, 3>> faces;
  faces.reserve(4 * tri.n_faces());
  for (auto f : tri.faces()) {
    // Corners c[k] and the midpoint m[k] of the halfedge leaving c[k].
    std::array<int, 3> c{}, m{};
    int k = 0;
    for (auto h : f.halfedges()) {
      c[k] = row_of[h.from().idx()];
      m[k] = midpoint_of[h.edge().idx()];
      ++k;
    }
    faces.push_back({c[0], m[0], m[2]});
    faces.push_back({c[1], m[1], m[0]});
    faces.push_back({c[2], m[2], m[1]});
    faces.push_back({m[0], m[1], m[2]});
  }
  Mesh out = Mesh::from_arrays(positions, faces);
  return out;
}

}  // namespace r3m
