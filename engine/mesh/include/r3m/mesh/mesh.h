#pragma once
/// The engine's mesh: an OpenMesh triangle mesh whose vertices carry a stable
/// 64-bit id that survives every topology change (split, collapse, flip,
/// garbage collection), so per-vertex data can be matched across meshes.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstdint>
#include <vector>

namespace r3m {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3f;
  using Normal = OpenMesh::Vec3f;
  using Color = OpenMesh::Vec3f;  ///< linear RGB in [0,1]
  VertexAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal |
                   OpenMesh::Attributes::Color);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
  EdgeAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
};

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using VertexId = std::uint64_t;
using Vec3 = OpenMesh::Vec3f;

/// A triangle mesh with stable vertex ids and optional per-vertex colors.
/// Copyable (a deep copy, ids included).
class Mesh {
 public:
  Mesh();
  Mesh(const Mesh& other);
  Mesh& operator=(const Mesh& other);
  Mesh(Mesh&&) noexcept = default;
  Mesh& operator=(Mesh&&) noexcept = default;

  /// Builds a mesh from arrays; vertex i gets id i, so ids follow row order.
  /// Faces index `positions`; throws TopologyError if OpenMesh rejects a face
  /// (use load/build_mesh for untrusted input: it repairs instead).
  static Mesh from_arrays(const std::vector<Vec3>& positions,
                          const std::vector<std::array<int, 3>>& faces,
                          const std::vector<Vec3>& colors = {});

  TriMesh& tri() { return mesh_; }
  const TriMesh& tri() const { return mesh_; }

  std::size_t n_vertices() const { return mesh_.n_vertices(); }
  std::size_t n_faces() const { return mesh_.n_faces(); }
  std::size_t n_edges() const { return mesh_.n_edges(); }

  /// Adds a vertex with a fresh id.
  TriMesh::VertexHandle add_vertex(const Vec3& position);
  /// Stable id of a vertex.
  VertexId id(TriMesh::VertexHandle v) const { return mesh_.property(ids_, v); }
  /// Reassigns a vertex's id (e.g. a collapse survivor keeping its own);
  /// the caller keeps ids unique.
  void set_id(TriMesh::VertexHandle v, VertexId id);
  /// The id the next added vertex will get; ids are never reused.
  VertexId next_id() const { return next_id_; }
  /// Makes sure ids below `next` are never handed out again (a mesh rebuilt
  /// from saved arrays keeps the counter of the mesh it came from).
  void reserve_ids(VertexId next) { next_id_ = next > next_id_ ? next : next_id_; }
  /// Ids of all vertices in handle order.
  std::vector<VertexId> ids() const;

  /// Whether per-vertex colors are meaningful (loaded or assigned).
  bool has_colors() const { return has_colors_; }
  void set_has_colors(bool has) { has_colors_ = has; }

  /// Removes deleted elements; handles change, ids stay with their vertices.
  void garbage_collection() { mesh_.garbage_collection(); }

 private:
  TriMesh mesh_;
  OpenMesh::VPropHandleT<VertexId> ids_;
  VertexId next_id_ = 0;
  bool has_colors_ = false;
};

}  // namespace r3m
