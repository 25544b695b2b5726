#include "remesh_test_util.h"

#include <cmath>
#include <limits>

#include "r3m/mesh/mesh_tensors.h"

namespace r3m::test {

at::Tensor positions_of(const Mesh& mesh) { return to_tensors(mesh).vertices; }

Mesh make_grid(int n, bool union_jack) {
  std::vector<Vec3> points;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.f);
  }
  std::vector<std::array<int, 3>> faces;
  auto at = [n](int x, int y) { return y * (n + 1) + x; };
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const int a = at(x, y), b = at(x + 1, y), c = at(x + 1, y + 1), d = at(x, y + 1);
      if (union_jack && (x + y) % 2 == 1) {
        faces.push_back({a, b, d});
        faces.push_back({b, c, d});
      } else {
        faces.push_back({a, b, c});
        faces.push_back({a, c, d});
      }
    }
  }
  return Mesh::from_arrays(points, faces);
}

at::Tensor bumpy_positions(const Mesh& mesh, float amplitude, float cap_y) {
  at::Tensor p = positions_of(mesh);
  float* data = p.data_ptr<float>();
  for (int64_t i = 0; i < p.size(0); ++i) {
    float* q = data + 3 * i;
    if (q[1] <= cap_y) continue;
    const float r = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    if (r <= 0.f) continue;
    const float wave = std::sin(40.f * q[0]) * std::sin(40.f * q[2]);
    for (int k = 0; k < 3; ++k) q[k] += amplitude * wave * q[k] / r;
  }
  return p;
}

std::map<VertexId, Vec3> points_by_id(const Mesh& mesh) {
  std::map<VertexId, Vec3> out;
  for (auto v : mesh.tri().vertices()) out[mesh.id(v)] = mesh.tri().point(v);
  return out;
}

namespace {

OpenMesh::Vec3d point_d(const TriMesh& tri, TriMesh::VertexHandle v) {
  const Vec3& p = tri.point(v);
  return OpenMesh::Vec3d(p[0], p[1], p[2]);
}

OpenMesh::Vec3d area_normal(const TriMesh& tri, TriMesh::FaceHandle f) {
  OpenMesh::Vec3d p[3];
  int k = 0;
  for (auto v : tri.fv_range(f)) p[k++] = point_d(tri, v);
  return OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
}

}  // namespace

std::map<VertexId, std::vector<OpenMesh::Vec3d>> face_normals_around_by_id(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  std::map<VertexId, std::vector<OpenMesh::Vec3d>> out;
  for (auto v : tri.vertices()) {
    auto& list = out[mesh.id(v)];
    for (auto f : tri.vf_range(v)) list.push_back(area_normal(tri, f).normalized());
  }
  return out;
}

double min_face_area(const Mesh& mesh) {
  double smallest = std::numeric_limits<double>::infinity();
  for (auto f : mesh.tri().faces()) smallest = std::min(smallest, 0.5 * area_normal(mesh.tri(), f).norm());
  return smallest;
}

}  // namespace r3m::test
