#include "r3m/mesh/gltf.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <ostream>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

// Appends `bytes` to the one buffer as a new bufferView (4-byte aligned, as
// every accessor component here needs) and returns the view's index.
int add_view(tinygltf::Model& model, const void* bytes, std::size_t size, int target) {
  auto& data = model.buffers[0].data;
  data.resize((data.size() + 3) / 4 * 4, 0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* begin = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), begin, begin + size);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

template <typename T>
int add_accessor(tinygltf::Model& model, const std::vector<T>& rows, int type, int component, int target) {
  tinygltf::Accessor accessor;
  accessor.bufferView = add_view(model, rows.data(), rows.size() * sizeof(T), target);
  accessor.componentType = component;
  accessor.type = type;
  accessor.count = rows.size();
  model.accessors.push_back(accessor);
  return static_cast<int>(model.accessors.size()) - 1;
}

// POSITION must state its bounds (glTF 2.0, 3.6.2.1).
void set_bounds(tinygltf::Accessor& accessor, const std::vector<Vec3>& positions) {
  accessor.minValues.assign(3, positions.empty() ? 0.0 : positions[0][0]);
  accessor.maxValues = accessor.minValues;
  for (int k = 0; k < 3; ++k) {
    double lo = positions.empty() ? 0.0 : positions[0][k], hi = lo;
    for (const Vec3& p : positions) lo = std::min<double>(lo, p[k]), hi = std::max<double>(hi, p[k]);
    accessor.minValues[k] = lo;
    accessor.maxValues[k] = hi;
  }
}

void check_arrays(const GlbMesh& mesh) {
  const std::size_t n = mesh.positions.size();
  if (mesh.faces.empty()) throw InputError("glb: the mesh has no faces (glTF accessors need at least one element)");
  auto check_rows = [n](std::size_t rows, const char* name) {
    if (rows != 0 && rows != n)
      throw InputError(std::string("glb: ") + name + " has " + std::to_string(rows) + " rows for " +
                       std::to_string(n) + " positions");
  };
  check_rows(mesh.normals.size(), "normals");
  check_rows(mesh.colors.size(), "colors");
  check_rows(mesh.uvs.size(), "uvs");
  if (mesh.uvs.empty() != mesh.base_color_png.empty())
    throw InputError("glb: uvs and a base color texture go together (got only one of them)");
  for (const auto& face : mesh.faces) {
    for (int corner : face) {
      if (corner < 0 || static_cast<std::size_t>(corner) >= n)
        throw InputError("glb: face index " + std::to_string(corner) + " outside 0.." + std::to_string(n) + ")");
    }
  }
}

// Unlit-looking PBR: no metal, fully rough, white base (COLOR_0 and the
// texture multiply it).
void add_material(tinygltf::Model& model, const GlbMesh& mesh) {
  tinygltf::Material material;
  material.name = "textr3mesh";
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  material.doubleSided = true;
  if (!mesh.base_color_png.empty()) {
    tinygltf::Image image;
    image.mimeType = "image/png";
    image.bufferView = add_view(model, mesh.base_color_png.data(), mesh.base_color_png.size(), 0);
    model.images.push_back(image);
    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    model.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.source = 0;
    texture.sampler = 0;
    model.textures.push_back(texture);
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
  }
  model.materials.push_back(material);
}

tinygltf::Primitive add_primitive(tinygltf::Model& model, const GlbMesh& mesh) {
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.material = 0;
  const int position = add_accessor(model, mesh.positions, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                    TINYGLTF_TARGET_ARRAY_BUFFER);
  set_bounds(model.accessors[position], mesh.positions);
  primitive.attributes["POSITION"] = position;
  if (!mesh.normals.empty())
    primitive.attributes["NORMAL"] = add_accessor(model, mesh.normals, TINYGLTF_TYPE_VEC3,
                                                  TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!mesh.colors.empty())
    primitive.attributes["COLOR_0"] = add_accessor(model, mesh.colors, TINYGLTF_TYPE_VEC3,
                                                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
  if (!mesh.uvs.empty())
    primitive.attributes["TEXCOORD_0"] = add_accessor(model, mesh.uvs, TINYGLTF_TYPE_VEC2,
                                                      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.indices = add_accessor(model, mesh.faces, TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                   TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  model.accessors[primitive.indices].count = mesh.faces.size() * 3;  // one index per corner
  return primitive;
}

}  // namespace

GlbMesh glb_mesh(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  GlbMesh out;
  std::vector<int> row(tri.n_vertices(), -1);
  for (auto v : tri.vertices()) {
    row[v.idx()] = static_cast<int>(out.positions.size());
    out.positions.push_back(tri.point(v));
    if (mesh.has_colors()) out.colors.push_back(tri.color(v));
  }
  out.normals.assign(out.positions.size(), Vec3(0, 0, 0));
  for (auto f : tri.faces()) {
    std::array<int, 3> face{};
    int k = 0;
    for (auto v : f.vertices()) face[k++] = row[v.idx()];
    out.faces.push_back(face);
    const Vec3& a = out.positions[face[0]];
    // The cross product's length is twice the area: area weighting for free.
    const Vec3 n = OpenMesh::cross(out.positions[face[1]] - a, out.positions[face[2]] - a);
    for (int corner : face) out.normals[corner] += n;
  }
  for (Vec3& n : out.normals) {
    const float length = n.norm();
    n = length > 0 ? n / length : Vec3(0, 0, 1);  // an isolated or degenerate vertex still needs a unit normal
  }
  return out;
}

void write_glb(const GlbMesh& mesh, std::ostream& out) {
  check_arrays(mesh);
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "textr3mesh";
  model.buffers.resize(1);
  add_material(model, mesh);
  tinygltf::Mesh gltf_mesh;
  gltf_mesh.primitives.push_back(add_primitive(model, mesh));
  model.meshes.push_back(gltf_mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/false, /*writeBinary=*/true) || !out)
    throw FileAccessError("glb: the output stream failed");
}

}  // namespace r3m
