#include "r3m/remesh/quality.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace r3m {

int valence_error(const TriMesh& tri, TriMesh::VertexHandle v) {
  const int optimal = tri.is_boundary(v) ? 4 : 6;
  return static_cast<int>(tri.valence(v)) - optimal;
}

long valence_energy(const TriMesh& tri) {
  long phi = 0;
  for (auto v : tri.vertices()) {
    const long e = valence_error(tri, v);
    phi += e * e;
  }
  return phi;
}

namespace {

using Vec3d = OpenMesh::Vec3d;

// A triangle's corners in double precision.
std::array<Vec3d, 3> corners_d(const TriMesh& tri, TriMesh::FaceHandle f) {
  std::array<Vec3d, 3> p;
  int k = 0;
  for (auto v : tri.fv_range(f)) {
    const Vec3& q = tri.point(v);
    p[k++] = Vec3d(q[0], q[1], q[2]);
  }
  return p;
}

// Angle at corner a of triangle (a, b, c), in degrees.
double corner_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d u = b - a, w = c - a;
  const double denom = u.norm() * w.norm();
  if (denom <= 0.0) return 0.0;
  const double cosine = std::clamp(OpenMesh::dot(u, w) / denom, -1.0, 1.0);
  return std::acos(cosine) * 180.0 / M_PI;
}

}  // namespace

double min_angle_degrees(const TriMesh& tri) {
  double smallest = 180.0;
  for (auto f : tri.faces()) {
    const std::array<Vec3d, 3> p = corners_d(tri, f);
    for (int i = 0; i < 3; ++i) smallest = std::min(smallest, corner_angle(p[i], p[(i + 1) % 3], p[(i + 2) % 3]));
  }
  return smallest;
}

double surface_area(const TriMesh& tri) {
  double area = 0.0;
  for (auto f : tri.faces()) {
    const std::array<Vec3d, 3> p = corners_d(tri, f);
    area += 0.5 * OpenMesh::cross(p[1] - p[0], p[2] - p[0]).norm();
  }
  return area;
}

}  // namespace r3m
