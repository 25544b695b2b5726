#include "r3m/eval/coarsen.h"

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <array>
#include <string>
#include <vector>

#include "r3m/core/errors.h"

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

}  // namespace

Mesh decimate(const Mesh& mesh, std::size_t target_vertices) {
  if (target_vertices < 4) {
    throw InputError("decimation target must be at least 4 vertices, got " + std::to_string(target_vertices));
  }
  if (mesh.n_faces() == 0) throw InputError("cannot decimate a mesh without faces");
  if (mesh.n_vertices() <= target_vertices) return compact_copy(mesh.tri());
  TriMesh tri = mesh.tri();
  OpenMesh::Decimater::DecimaterT<TriMesh> decimater(tri);
  OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
  decimater.add(quadric);
  decimater.initialize();
  decimater.decimate_to(target_vertices);
  tri.garbage_collection();
  return compact_copy(tri);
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
