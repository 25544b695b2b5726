#include "r3m/mesh/mesh.h"

#include <string>

#include "r3m/core/errors.h"

namespace r3m {

namespace {
constexpr const char* kIdProperty = "r3m:vertex_id";
}

Mesh::Mesh() {
  mesh_.add_property(ids_, kIdProperty);
  // Status flags must exist before any delete or collapse (OpenMesh asserts).
  mesh_.request_vertex_status();
  mesh_.request_edge_status();
  mesh_.request_face_status();
}

// OpenMesh copies properties with the kernel; the handle is re-resolved by
// name so that it refers to this mesh's copy.
Mesh::Mesh(const Mesh& other)
    : mesh_(other.mesh_), next_id_(other.next_id_), has_colors_(other.has_colors_) {
  if (!mesh_.get_property_handle(ids_, kIdProperty)) mesh_.add_property(ids_, kIdProperty);
}

Mesh& Mesh::operator=(const Mesh& other) {
  if (this != &other) {
    Mesh copy(other);
    *this = std::move(copy);
  }
  return *this;
}

Mesh Mesh::from_arrays(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& faces,
                       const std::vector<Vec3>& colors) {
  Mesh mesh;
  auto& tri = mesh.tri();
  tri.reserve(positions.size(), positions.size() + faces.size(), faces.size());
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(positions.size());
  for (const Vec3& p : positions) handles.push_back(mesh.add_vertex(p));
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto& face = faces[f];
    for (int corner : face) {
      if (corner < 0 || static_cast<std::size_t>(corner) >= positions.size()) {
        throw IndexRangeError("face " + std::to_string(f) + " references vertex " + std::to_string(corner) +
                              " but there are " + std::to_string(positions.size()) + " vertices");
      }
    }
    if (!tri.add_face(handles[face[0]], handles[face[1]], handles[face[2]]).is_valid()) {
      throw TopologyError("face " + std::to_string(f) + " makes the mesh non-manifold");
    }
  }
  if (!colors.empty()) {
    for (std::size_t i = 0; i < handles.size() && i < colors.size(); ++i) tri.set_color(handles[i], colors[i]);
    mesh.set_has_colors(true);
  }
  return mesh;
}

TriMesh::VertexHandle Mesh::add_vertex(const Vec3& position) {
  const auto v = mesh_.add_vertex(position);
  mesh_.property(ids_, v) = next_id_++;
  mesh_.set_color(v, Vec3(0.5f, 0.5f, 0.5f));
  return v;
}

void Mesh::set_id(TriMesh::VertexHandle v, VertexId id) {
  mesh_.property(ids_, v) = id;
  if (id >= next_id_) next_id_ = id + 1;
}

std::vector<VertexId> Mesh::ids() const {
  std::vector<VertexId> out;
  out.reserve(mesh_.n_vertices());
  for (auto v : mesh_.vertices()) out.push_back(id(v));
  return out;
}

}  // namespace r3m
