#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <vector>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/gltf.h"
#include "r3m/mesh/io.h"

namespace r3m {

namespace {

// Row index of every live vertex, in handle order (deleted ones skipped).
std::vector<int> vertex_rows(const TriMesh& tri) {
  std::vector<int> row(tri.n_vertices(), -1);
  int next = 0;
  for (auto v : tri.vertices()) row[v.idx()] = next++;
  return row;
}

std::uint8_t to_byte(float c) {
  const float clamped = std::fmin(1.f, std::fmax(0.f, c));
  return static_cast<std::uint8_t>(std::lround(clamped * 255.f));
}

template <typename T>
void put(std::vector<char>& buffer, T value) {
  const auto at = buffer.size();
  buffer.resize(at + sizeof(T));
  std::memcpy(buffer.data() + at, &value, sizeof(T));
}

}  // namespace

void write_obj(const Mesh& mesh, std::ostream& out) {
  const TriMesh& tri = mesh.tri();
  out << "# written by textr3mesh\n";
  char line[160];
  // %.9g round-trips every float exactly.
  for (auto v : tri.vertices()) {
    const Vec3& p = tri.point(v);
    int len = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g", p[0], p[1], p[2]);
    if (mesh.has_colors()) {
      const Vec3& c = tri.color(v);
      len += std::snprintf(line + len, sizeof line - len, " %.9g %.9g %.9g", c[0], c[1], c[2]);
    }
    line[len++] = '\n';
    out.write(line, len);
  }
  const auto row = vertex_rows(tri);
  for (auto f : tri.faces()) {
    int corner[3], k = 0;
    for (auto v : f.vertices()) corner[k++] = row[v.idx()] + 1;
    const int len = std::snprintf(line, sizeof line, "f %d %d %d\n", corner[0], corner[1], corner[2]);
    out.write(line, len);
  }
}

void write_ply(const Mesh& mesh, std::ostream& out) {
  const TriMesh& tri = mesh.tri();
  std::size_t n_vertices = 0, n_faces = 0;
  for ([[maybe_unused]] auto v : tri.vertices()) ++n_vertices;
  for ([[maybe_unused]] auto f : tri.faces()) ++n_faces;
  out << "ply\nformat binary_little_endian 1.0\ncomment written by textr3mesh\n"
      << "element vertex " << n_vertices << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (mesh.has_colors()) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << n_faces << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<char> buffer;
  buffer.reserve(n_vertices * 15 + n_faces * 13);
  for (auto v : tri.vertices()) {
    const Vec3& p = tri.point(v);
    for (int k = 0; k < 3; ++k) put<float>(buffer, p[k]);
    if (mesh.has_colors()) {
      for (int k = 0; k < 3; ++k) put<std::uint8_t>(buffer, to_byte(tri.color(v)[k]));
    }
  }
  const auto row = vertex_rows(tri);
  for (auto f : tri.faces()) {
    put<std::uint8_t>(buffer, 3);
    for (auto v : f.vertices()) put<std::int32_t>(buffer, row[v.idx()]);
  }
  out.write(buffer.data(), static_cast<std::streamsize>(buffer.size()));
}

void save_mesh(const Mesh& mesh, const std::filesystem::path& path) {
  const std::string ext = mesh_extension(path);
  if (ext != "obj" && ext != "ply" && ext != "glb") {
    throw UnsupportedFormatError("cannot write '" + path.string() + "': unsupported output format '." + ext +
                                 "'; use .obj, .ply or .glb");
  }
  write_file_atomically(path, [&](std::ostream& out) {
    if (ext == "obj") {
      write_obj(mesh, out);
    } else if (ext == "ply") {
      write_ply(mesh, out);
    } else {
      write_glb(glb_mesh(mesh), out);
    }
  });
}

}  // namespace r3m
