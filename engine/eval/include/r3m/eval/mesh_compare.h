#pragma once
/// Geometric distance between two meshes: Chamfer distance and normal
/// consistency on area-uniform surface samples, matched with a KD-tree.
#include <cstdint>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// Points sampled uniformly by area, each with its face's unit normal.
struct SurfaceSamples {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
};

/// `count` area-uniform samples of `mesh`'s live faces (reproducible for a
/// seed). Throws InputError when count < 1 or the mesh has no face of
/// positive area.
SurfaceSamples sample_surface(const Mesh& mesh, std::size_t count, std::uint64_t seed);

struct CompareOptions {
  /// Samples per mesh (default 60000).
  std::size_t samples = 60000;
  /// Seeds both meshes' sampling (default 0).
  std::uint64_t seed = 0;
};

/// How far `result` is from `reference`, both first normalized into their
/// own unit box (centered, largest side 1).
struct MeshComparison {
  /// Symmetric Chamfer: mean squared nearest-sample distance, result ->
  /// reference plus reference -> result.
  double chamfer = 0;
  /// Mean |cos| between each sample's face normal and its nearest
  /// neighbour's in the other mesh, over both directions (1 = perfect).
  double normal_consistency = 0;
};

MeshComparison compare_meshes(const Mesh& result, const Mesh& reference, const CompareOptions& options = {});

}  // namespace r3m
