#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "r3m/core/errors.h"
#include "r3m/mesh/io.h"
#include "io_sizes.h"

namespace r3m {
namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------
// OpenMesh readers feed this importer, which records the raw polygon soup
// instead of building a half-edge mesh (that would silently drop the faces
// we want to report and repair).
// ---------------------------------------------------------------------------

class SoupImporter : public OpenMesh::IO::BaseImporter {
 public:
  using VertexHandle = OpenMesh::VertexHandle;
  using HalfedgeHandle = OpenMesh::HalfedgeHandle;
  using EdgeHandle = OpenMesh::EdgeHandle;
  using FaceHandle = OpenMesh::FaceHandle;
  explicit SoupImporter(MeshSoup& soup) : soup_(soup) {}

  VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    soup_.positions.push_back(p);
    return VertexHandle(static_cast<int>(soup_.positions.size() - 1));
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d& p) override { return add_vertex(OpenMesh::Vec3f(p)); }
  VertexHandle add_vertex() override { return add_vertex(OpenMesh::Vec3f(0, 0, 0)); }
  FaceHandle add_face(const VHandles& corners) override {
    for (const auto& v : corners) soup_.indices.push_back(v.idx());
    soup_.polygon_sizes.push_back(static_cast<std::uint32_t>(corners.size()));
    return FaceHandle(static_cast<int>(soup_.polygon_sizes.size() - 1));
  }
  void set_color(VertexHandle v, const OpenMesh::Vec3uc& c) override { store_color(v, OpenMesh::Vec3f(c) / 255.f); }
  void set_color(VertexHandle v, const OpenMesh::Vec4uc& c) override {
    store_color(v, OpenMesh::Vec3f(c[0], c[1], c[2]) / 255.f);
  }
  void set_color(VertexHandle v, const OpenMesh::Vec3f& c) override { store_color(v, c); }
  void set_color(VertexHandle v, const OpenMesh::Vec4f& c) override { store_color(v, {c[0], c[1], c[2]}); }
  void set_point(VertexHandle v, const OpenMesh::Vec3f& p) override { soup_.positions.at(v.idx()) = p; }
  size_t n_vertices() const override { return soup_.positions.size(); }
  size_t n_faces() const override { return soup_.polygon_sizes.size(); }
  size_t n_edges() const override { return 0; }
  bool has_colors() const { return colored_ > 0 && colored_ == soup_.positions.size(); }

  // Everything below carries data the engine does not use.
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  void store_color(VertexHandle v, const OpenMesh::Vec3f& c) {
    if (v.idx() < 0) return;
    if (soup_.colors.size() < soup_.positions.size()) soup_.colors.resize(soup_.positions.size(), {0.5f, 0.5f, 0.5f});
    soup_.colors[v.idx()] = c;
    ++colored_;
  }

  MeshSoup& soup_;
  std::size_t colored_ = 0;
};

MeshSoup read_with_openmesh(const fs::path& path) {
  check_declared_sizes(path, mesh_extension(path));
  MeshSoup soup;
  SoupImporter importer(soup);
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexColor;
  if (!OpenMesh::IO::IOManager().read(path.string(), importer, options)) {
    throw ParseError("'" + path.string() + "' could not be parsed as " + mesh_extension(path) +
                     " (corrupt or truncated file?)");
  }
  if (!importer.has_colors()) soup.colors.clear();
  return soup;
}

// ---------------------------------------------------------------------------
// OBJ through tinyobjloader: polygons kept (we triangulate and count them),
// vt/vn/material lines tolerated, `v x y z r g b` colors when every vertex has them.
// ---------------------------------------------------------------------------

// tinyobjloader reads "nan", "inf" and malformed numbers as 0 without a
// word; this pass over the `v` lines turns them into errors with a line number.
void check_obj_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.find('\0') != std::string::npos) {
      throw ParseError("'" + path.string() + "' line " + std::to_string(number) +
                       " holds binary data: not a text OBJ file");
    }
    const char* p = line.c_str();
    while (*p == ' ' || *p == '\t') ++p;
    if (p[0] != 'v' || (p[1] != ' ' && p[1] != '\t')) continue;
    p += 2;
    for (int axis = 0; axis < 3; ++axis) {
      char* end = nullptr;
      const double value = std::strtod(p, &end);
      if (end == p) {
        throw ParseError("'" + path.string() + "' line " + std::to_string(number) +
                         ": a vertex needs 3 numeric coordinates, got '" + line + "'");
      }
      if (!std::isfinite(value)) {
        throw NonFiniteError("'" + path.string() + "' line " + std::to_string(number) +
                             ": vertex has a non-finite coordinate ('" + line + "'); fix or remove it");
      }
      p = end;
    }
  }
}

MeshSoup read_obj(const fs::path& path) {
  check_obj_text(path);
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warnings, errors;
  const std::string folder = path.parent_path().string() + "/";
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warnings, &errors, path.c_str(), folder.c_str(),
                                   /*triangulate=*/false, /*default_vcols_fallback=*/false);
  if (!ok) {
    const std::string first_line = errors.substr(0, errors.find('\n'));
    throw ParseError("'" + path.string() + "' is not a valid OBJ file: " + first_line);
  }
  MeshSoup soup;
  const std::size_t n = attrib.vertices.size() / 3;
  soup.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    soup.positions[i] = Vec3(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
  }
  if (attrib.colors.size() == attrib.vertices.size()) {
    soup.colors.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      soup.colors[i] = Vec3(attrib.colors[3 * i], attrib.colors[3 * i + 1], attrib.colors[3 * i + 2]);
    }
  }
  for (const auto& shape : shapes) {
    for (const auto& corner : shape.mesh.indices) soup.indices.push_back(corner.vertex_index);
    soup.polygon_sizes.insert(soup.polygon_sizes.end(), shape.mesh.num_face_vertices.begin(),
                              shape.mesh.num_face_vertices.end());
  }
  if (soup.positions.empty() && soup.polygon_sizes.empty()) {
    throw ParseError("'" + path.string() + "' has no OBJ vertex or face lines: not an OBJ mesh");
  }
  return soup;
}

void check_readable_file(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) {
    throw FileNotFoundError("'" + path.string() + "' does not exist; check the path");
  }
  if (!fs::is_regular_file(status)) {
    throw NotAFileError("'" + path.string() + "' is not a regular file (a directory?); give a mesh file");
  }
  if (!std::ifstream(path, std::ios::binary)) {
    throw FileAccessError("'" + path.string() + "' cannot be opened for reading; check its permissions");
  }
  if (fs::file_size(path, ec) == 0) {
    throw EmptyMeshError("'" + path.string() + "' is an empty file (0 bytes)");
  }
}

}  // namespace

std::string mesh_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

MeshSoup read_mesh_soup(const fs::path& path) {
  check_readable_file(path);
  const std::string ext = mesh_extension(path);
  if (ext == "obj") return read_obj(path);
  if (ext == "ply" || ext == "off" || ext == "stl") return read_with_openmesh(path);
  throw UnsupportedFormatError("'" + path.string() + "': unsupported mesh format '." + ext +
                               "'; use .obj, .ply, .off or .stl");
}

BuiltMesh load_mesh(const fs::path& path) { return build_mesh(read_mesh_soup(path), path.string()); }

void silence_openmesh_streams() {
  omerr().disable();
  omlog().disable();
  omout().disable();
}

}  // namespace r3m
