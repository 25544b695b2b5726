#include "r3m/mesh/normalize.h"

#include <algorithm>

namespace r3m {

BoundingBox bounding_box(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  BoundingBox box;
  bool first = true;
  for (auto v : tri.vertices()) {
    const Vec3& p = tri.point(v);
    if (first) {
      box.min = box.max = p;
      first = false;
    }
    box.min.minimize(p);
    box.max.maximize(p);
  }
  return box;
}

NormalizeTransform unit_box_transform(const Mesh& mesh) {
  const BoundingBox box = bounding_box(mesh);
  const Vec3 extent = box.max - box.min;
  const float largest = std::max({extent[0], extent[1], extent[2]});
  NormalizeTransform t;
  t.center = (box.min + box.max) * 0.5f;
  t.scale = largest > 0.f ? 1.f / largest : 1.f;
  return t;
}

NormalizeTransform normalize(Mesh& mesh) {
  const NormalizeTransform t = unit_box_transform(mesh);
  TriMesh& tri = mesh.tri();
  for (auto v : tri.vertices()) tri.set_point(v, t.apply(tri.point(v)));
  return t;
}

void denormalize(Mesh& mesh, const NormalizeTransform& transform) {
  TriMesh& tri = mesh.tri();
  for (auto v : tri.vertices()) tri.set_point(v, transform.invert(tri.point(v)));
}

}  // namespace r3m
