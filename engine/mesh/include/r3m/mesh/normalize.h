#pragma once
/// Normalization to the unit bounding box (centered at the origin, largest
/// side 1), the frame the NSF and the cameras expect, and back.
#include "r3m/mesh/mesh.h"

namespace r3m {

/// p_normalized = (p - center) * scale.
struct NormalizeTransform {
  Vec3 center{0.f, 0.f, 0.f};
  float scale = 1.f;

  Vec3 apply(const Vec3& p) const { return (p - center) * scale; }
  Vec3 invert(const Vec3& p) const { return p / scale + center; }
};

/// Axis-aligned bounding box of the live vertices.
struct BoundingBox {
  Vec3 min{0.f, 0.f, 0.f};
  Vec3 max{0.f, 0.f, 0.f};
};

BoundingBox bounding_box(const Mesh& mesh);

/// The transform that maps `mesh` into the unit box. A mesh whose bounding
/// box is a single point gets scale 1 (nothing to scale).
NormalizeTransform unit_box_transform(const Mesh& mesh);

/// Moves the vertices into the unit box and returns the transform used.
NormalizeTransform normalize(Mesh& mesh);

/// Applies the inverse of `transform`: back to input coordinates.
void denormalize(Mesh& mesh, const NormalizeTransform& transform);

}  // namespace r3m
