#include "r3m/mesh/mesh_tensors.h"

#include <ATen/ATen.h>

#include <string>
#include <unordered_set>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

std::string shape_of(const at::Tensor& t) {
  std::string out = "[";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? "," : "") + std::to_string(t.size(d));
  return out + "] " + std::string(c10::toString(t.scalar_type()));
}

void require_rows3(const at::Tensor& t, const char* name, at::ScalarType dtype, const char* dtype_name) {
  if (!t.defined() || t.dim() != 2 || t.size(1) != 3 || t.scalar_type() != dtype) {
    throw InputError(std::string(name) + " must be " + dtype_name + " [N,3], got " +
                     (t.defined() ? shape_of(t) : "an undefined tensor"));
  }
}

std::vector<TriMesh::VertexHandle> live_vertices(const TriMesh& tri) {
  std::vector<TriMesh::VertexHandle> out;
  out.reserve(tri.n_vertices());
  for (auto v : tri.vertices()) out.push_back(v);
  return out;
}

void require_row_count(const at::Tensor& t, std::size_t n, const char* name) {
  if (static_cast<std::size_t>(t.size(0)) != n) {
    throw InputError(std::string(name) + " has " + std::to_string(t.size(0)) + " rows but the mesh has " +
                     std::to_string(n) + " vertices");
  }
}

}  // namespace

MeshTensors to_tensors(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  const auto vertices = live_vertices(tri);
  const auto n = static_cast<int64_t>(vertices.size());
  std::vector<int64_t> row_of(tri.n_vertices(), -1);
  MeshTensors out;
  out.vertices = at::empty({n, 3}, at::kFloat);
  out.ids = at::empty({n}, at::kLong);
  auto pos = out.vertices.accessor<float, 2>();
  auto ids = out.ids.accessor<int64_t, 1>();
  for (int64_t i = 0; i < n; ++i) {
    const auto v = vertices[i];
    row_of[v.idx()] = i;
    const Vec3& p = tri.point(v);
    for (int k = 0; k < 3; ++k) pos[i][k] = p[k];
    ids[i] = static_cast<int64_t>(mesh.id(v));
  }
  std::vector<int64_t> faces;
  faces.reserve(tri.n_faces() * 3);
  for (auto f : tri.faces()) {
    for (auto v : f.vertices()) faces.push_back(row_of[v.idx()]);
  }
  out.faces = at::tensor(faces, at::kLong).view({-1, 3});
  if (mesh.has_colors()) {
    out.colors = at::empty({n, 3}, at::kFloat);
    auto col = out.colors.accessor<float, 2>();
    for (int64_t i = 0; i < n; ++i) {
      const Vec3& c = tri.color(vertices[i]);
      for (int k = 0; k < 3; ++k) col[i][k] = c[k];
    }
  }
  return out;
}

Mesh from_tensors(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& ids,
                  const at::Tensor& colors) {
  require_rows3(vertices, "vertices", at::kFloat, "float32");
  require_rows3(faces, "faces", at::kLong, "int64");
  const auto n = static_cast<std::size_t>(vertices.size(0));
  const at::Tensor v = vertices.contiguous();
  const at::Tensor f = faces.contiguous();
  std::vector<Vec3> positions(n);
  const float* vp = v.data_ptr<float>();
  for (std::size_t i = 0; i < n; ++i) positions[i] = Vec3(vp[3 * i], vp[3 * i + 1], vp[3 * i + 2]);
  std::vector<std::array<int, 3>> tris(static_cast<std::size_t>(f.size(0)));
  const int64_t* fp = f.data_ptr<int64_t>();
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) tris[t][k] = static_cast<int>(fp[3 * t + k]);
  }
  std::vector<Vec3> rgb;
  if (colors.defined()) {
    require_rows3(colors, "colors", at::kFloat, "float32");
    require_row_count(colors, n, "colors");
    const at::Tensor c = colors.contiguous();
    const float* cp = c.data_ptr<float>();
    rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i) rgb[i] = Vec3(cp[3 * i], cp[3 * i + 1], cp[3 * i + 2]);
  }
  Mesh mesh = Mesh::from_arrays(positions, tris, rgb);
  if (ids.defined()) {
    if (ids.dim() != 1 || ids.scalar_type() != at::kLong) {
      throw InputError("ids must be int64 [N], got " + shape_of(ids));
    }
    require_row_count(ids, n, "ids");
    const at::Tensor id = ids.contiguous();
    const int64_t* ip = id.data_ptr<int64_t>();
    std::unordered_set<int64_t> seen;
    for (std::size_t i = 0; i < n; ++i) {
      if (ip[i] < 0 || !seen.insert(ip[i]).second) {
        throw InputError("ids must be unique and non-negative; id " + std::to_string(ip[i]) + " at row " +
                         std::to_string(i) + " is not");
      }
      mesh.set_id(TriMesh::VertexHandle(static_cast<int>(i)), static_cast<VertexId>(ip[i]));
    }
  }
  return mesh;
}

void set_positions(Mesh& mesh, const at::Tensor& vertices) {
  require_rows3(vertices, "vertices", at::kFloat, "float32");
  TriMesh& tri = mesh.tri();
  const auto handles = live_vertices(tri);
  require_row_count(vertices, handles.size(), "vertices");
  const at::Tensor v = vertices.contiguous();
  const float* vp = v.data_ptr<float>();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    tri.set_point(handles[i], Vec3(vp[3 * i], vp[3 * i + 1], vp[3 * i + 2]));
  }
}

void set_colors(Mesh& mesh, const at::Tensor& colors) {
  require_rows3(colors, "colors", at::kFloat, "float32");
  TriMesh& tri = mesh.tri();
  const auto handles = live_vertices(tri);
  require_row_count(colors, handles.size(), "colors");
  const at::Tensor c = colors.contiguous();
  const float* cp = c.data_ptr<float>();
  for (std::size_t i = 0; i < handles.size(); ++i) {
    tri.set_color(handles[i], Vec3(cp[3 * i], cp[3 * i + 1], cp[3 * i + 2]));
  }
  mesh.set_has_colors(true);
}

at::Tensor vertex_normals(const at::Tensor& vertices, const at::Tensor& faces) {
  const at::Tensor a = vertices.index_select(0, faces.select(1, 0));
  const at::Tensor b = vertices.index_select(0, faces.select(1, 1));
  const at::Tensor c = vertices.index_select(0, faces.select(1, 2));
  const at::Tensor face_n = at::cross(b - a, c - a, 1);
  at::Tensor n = at::zeros_like(vertices);
  for (int k = 0; k < 3; ++k) n.index_add_(0, faces.select(1, k), face_n);
  return n / n.norm(2, 1, true).clamp_min(1e-12);
}

}  // namespace r3m
