#include "r3m/eval/mesh_compare.h"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include "r3m/core/errors.h"
#include "r3m/mesh/normalize.h"

namespace r3m {

namespace {

// nanoflann's dataset interface over a sample set.
struct PointCloud {
  const std::vector<Vec3>& points;
  std::size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(std::size_t i, std::size_t dim) const { return points[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;  // let nanoflann compute it
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointCloud>, PointCloud, 3>;

struct Triangle {
  Vec3 a, b, c, normal;
};

std::vector<Triangle> triangles(const TriMesh& tri, std::vector<double>& cumulative_area) {
  std::vector<Triangle> out;
  double total = 0;
  for (auto f : tri.faces()) {
    Vec3 p[3];
    int k = 0;
    for (auto v : f.vertices()) p[k++] = tri.point(v);
    const Vec3 n = OpenMesh::cross(p[1] - p[0], p[2] - p[0]);
    const double area = 0.5 * n.norm();
    if (!(area > 0.0) || !std::isfinite(area)) continue;
    total += area;
    out.push_back({p[0], p[1], p[2], n / n.norm()});
    cumulative_area.push_back(total);
  }
  return out;
}

// One-way means over `from`: squared distance and |cos| to the nearest sample of `to`.
std::pair<double, double> nearest_terms(const SurfaceSamples& from, const SurfaceSamples& to) {
  const PointCloud cloud{to.points};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  double squared = 0, cosine = 0;
  for (std::size_t i = 0; i < from.points.size(); ++i) {
    std::uint32_t index = 0;
    float distance2 = 0;
    tree.knnSearch(from.points[i].data(), 1, &index, &distance2);
    squared += distance2;
    cosine += std::abs(OpenMesh::dot(from.normals[i], to.normals[index]));
  }
  const double n = static_cast<double>(from.points.size());
  return {squared / n, cosine / n};
}

}  // namespace

SurfaceSamples sample_surface(const Mesh& mesh, std::size_t count, std::uint64_t seed) {
  if (count < 1) throw InputError("surface sampling needs at least one sample");
  std::vector<double> cumulative;
  const std::vector<Triangle> faces = triangles(mesh.tri(), cumulative);
  if (faces.empty()) throw InputError("cannot sample a mesh without a face of positive area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  SurfaceSamples out;
  out.points.reserve(count);
  out.normals.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double at = unit(rng) * cumulative.back();
    const std::size_t f = std::min<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin(), faces.size() - 1);
    // Uniform in the triangle: fold the unit square's upper half back.
    double u = unit(rng), v = unit(rng);
    if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
    const Triangle& t = faces[f];
    out.points.push_back(t.a + (t.b - t.a) * static_cast<float>(u) + (t.c - t.a) * static_cast<float>(v));
    out.normals.push_back(t.normal);
  }
  return out;
}

MeshComparison compare_meshes(const Mesh& result, const Mesh& reference, const CompareOptions& options) {
  Mesh a = result, b = reference;
  normalize(a);
  normalize(b);
  const SurfaceSamples sa = sample_surface(a, options.samples, options.seed);
  const SurfaceSamples sb = sample_surface(b, options.samples, options.seed + 1);
  const auto [ab_squared, ab_cos] = nearest_terms(sa, sb);
  const auto [ba_squared, ba_cos] = nearest_terms(sb, sa);
  return {ab_squared + ba_squared, 0.5 * (ab_cos + ba_cos)};
}

}  // namespace r3m
