#include "gl/mesh_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iterator>
#include <limits>
#include <string>

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

#include "gl/shader_sources.h"

// Layout: mesh_vao_ reads position_vbo_ (attribute 0, vec3), color_vbo_ (1,
// vec3) and scalar_vbo_ (2, float) with index_ebo_; a missing color or scalar
// array becomes a constant attribute at draw time. ghost_vao_ reads
// ghost_vbo_ (0) with ghost_ebo_. marker_vao_ reads marker_vbo_ interleaved
// (0: vec3 position, 1: vec4 color). colormap_texture_ is 256 x 1 RGB32F.

namespace r3m::viewer {

namespace {

constexpr GLuint kPosition = 0, kColor = 1, kScalar = 2;
constexpr float kNoColorGrey = 0.72f;

// Surface shader modes (MODE in surface.frag).
constexpr int kModeColors = 0, kModeGrey = 1, kModeHeatmap = 2, kModeGhost = 3, kModeWireOnly = 4;

void check_geometry(const MeshGeometry& mesh, const char* what) {
  const std::string name(what);
  if (mesh.positions.size() % 3 != 0)
    throw InputError(name + " upload: positions must hold 3 floats per vertex, got " +
                     std::to_string(mesh.positions.size()));
  if (mesh.faces.size() % 3 != 0)
    throw InputError(name + " upload: faces must hold 3 indices per triangle, got " +
                     std::to_string(mesh.faces.size()));
  if (!mesh.colors.empty() && mesh.colors.size() != mesh.positions.size())
    throw InputError(name + " upload: colors must be empty or 3 per vertex (" + std::to_string(mesh.positions.size()) +
                     "), got " + std::to_string(mesh.colors.size()));
  const std::size_t n = mesh.positions.size() / 3;
  for (std::uint32_t i : mesh.faces)
    if (i >= n)  // the GPU would read past the vertex buffer
      throw InputError(name + " upload: face index " + std::to_string(i) + " >= vertex count " + std::to_string(n));
}

// Attribute `index` of the bound VAO reads tightly packed floats of `buffer`.
void float_attribute(const GlApi& gl, unsigned buffer, GLuint index, GLint components) {
  gl.BindBuffer(GL_ARRAY_BUFFER, buffer);
  gl.VertexAttribPointer(index, components, GL_FLOAT, GL_FALSE, 0, nullptr);
}

template <typename T>
void buffer_data(const GlApi& gl, GLenum target, unsigned buffer, const std::vector<T>& data) {
  gl.BindBuffer(target, buffer);
  // A new data store each time: the size follows the counts (remeshing), and
  // respecifying lets the driver orphan the one still in use by a draw.
  gl.BufferData(target, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.empty() ? nullptr : data.data(),
                GL_DYNAMIC_DRAW);
}

// The camera center as (c, 1), from the view-projection alone: the eye is the
// point that projects to clip (0, 0, z, 0). For an orthographic camera that
// point is at infinity and (d, 0) gives the direction toward the camera.
glm::vec4 eye_from_view_projection(const glm::mat4& view_projection) {
  const glm::vec4 h = glm::inverse(view_projection) * glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);
  if (std::abs(h.w) > 1e-12f * glm::length(glm::vec3(h))) return h / h.w;
  return glm::vec4(-glm::normalize(glm::vec3(h)), 0.0f);
}

int uniform(const GlApi& gl, unsigned program, const char* name) { return gl.GetUniformLocation(program, name); }

// Six times the signed volume the faces enclose (positive: counter-clockwise from outside).
double signed_volume6(const MeshGeometry& mesh) {
  const auto at = [&](std::uint32_t i) {
    return glm::dvec3(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]);
  };
  double sum = 0.0;
  for (std::size_t f = 0; f + 2 < mesh.faces.size(); f += 3)
    sum += glm::dot(at(mesh.faces[f]), glm::cross(at(mesh.faces[f + 1]), at(mesh.faces[f + 2])));
  return sum;
}

// Every edge in exactly two faces that run it in opposite directions: the
// directed edges (a << 32 | b, sorted) repeat none and each one's reverse is there.
bool closed_and_oriented(const std::vector<std::uint32_t>& faces) {
  if (faces.empty()) return false;
  std::vector<std::uint64_t> edges;
  edges.reserve(faces.size());
  for (std::size_t f = 0; f + 2 < faces.size(); f += 3)
    for (int k = 0; k < 3; ++k) edges.push_back(std::uint64_t{faces[f + k]} << 32 | faces[f + (k + 1) % 3]);
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
  for (std::uint64_t e : edges)
    if (!std::binary_search(edges.begin(), edges.end(), (e << 32) | (e >> 32))) return false;
  return true;
}

Closedness orientation(const MeshGeometry& mesh) {
  const double volume = signed_volume6(mesh);
  return volume > 0.0 ? Closedness::Outward : volume < 0.0 ? Closedness::Inward : Closedness::Open;
}

}  // namespace

Closedness closedness(const MeshGeometry& mesh) {
  return closed_and_oriented(mesh.faces) ? orientation(mesh) : Closedness::Open;
}

MeshRenderer::MeshRenderer(const GlApi& gl) : gl_(gl) {
  surface_program(kModeColors, false);  // a shader that does not build fails here, not in a frame
  marker_program_ = build_program(gl_, "marker.vert", "marker.frag");

  gl_.GenVertexArrays(1, &mesh_vao_);
  gl_.GenBuffers(1, &position_vbo_);
  gl_.GenBuffers(1, &color_vbo_);
  gl_.GenBuffers(1, &scalar_vbo_);
  gl_.GenBuffers(1, &index_ebo_);
  gl_.BindVertexArray(mesh_vao_);
  float_attribute(gl_, position_vbo_, kPosition, 3);
  gl_.EnableVertexAttribArray(kPosition);
  float_attribute(gl_, color_vbo_, kColor, 3);  // enabled at draw time when colors exist
  float_attribute(gl_, scalar_vbo_, kScalar, 1);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, index_ebo_);  // recorded in the VAO

  gl_.GenVertexArrays(1, &ghost_vao_);
  gl_.GenBuffers(1, &ghost_vbo_);
  gl_.GenBuffers(1, &ghost_ebo_);
  gl_.BindVertexArray(ghost_vao_);
  float_attribute(gl_, ghost_vbo_, kPosition, 3);
  gl_.EnableVertexAttribArray(kPosition);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ghost_ebo_);

  gl_.GenVertexArrays(1, &marker_vao_);
  gl_.GenBuffers(1, &marker_vbo_);
  gl_.BindVertexArray(marker_vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, marker_vbo_);
  const GLsizei stride = sizeof(Marker);
  gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(Marker, position)));
  gl_.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(Marker, color)));
  gl_.EnableVertexAttribArray(0);
  gl_.EnableVertexAttribArray(1);
  gl_.BindVertexArray(0);
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);

  colormap_texture_ = new_linear_texture(gl_);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, 256, 1, 0, GL_RGB, GL_FLOAT, colormap_table(loaded_colormap_).data());
  gl_.BindTexture(GL_TEXTURE_2D, 0);
}

MeshRenderer::~MeshRenderer() {
  const unsigned buffers[] = {position_vbo_, color_vbo_, scalar_vbo_, index_ebo_, ghost_vbo_, ghost_ebo_, marker_vbo_};
  gl_.DeleteBuffers(static_cast<GLsizei>(std::size(buffers)), buffers);
  const unsigned arrays[] = {mesh_vao_, ghost_vao_, marker_vao_};
  gl_.DeleteVertexArrays(static_cast<GLsizei>(std::size(arrays)), arrays);
  gl_.DeleteTextures(1, &colormap_texture_);
  for (const auto& programs : surface_programs_)
    for (unsigned program : programs)
      if (program != 0) gl_.DeleteProgram(program);
  gl_.DeleteProgram(marker_program_);
}

void MeshRenderer::upload_mesh(const MeshGeometry& mesh) {
  ++uploads_;
  check_geometry(mesh, "mesh");
  buffer_data(gl_, GL_ARRAY_BUFFER, position_vbo_, mesh.positions);
  has_colors_ = !mesh.colors.empty() && !mesh.positions.empty();
  buffer_data(gl_, GL_ARRAY_BUFFER, color_vbo_, has_colors_ ? mesh.colors : std::vector<float>{});
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);
  // The element buffer binding is VAO state: bind the VAO, not just the buffer.
  gl_.BindVertexArray(mesh_vao_);
  buffer_data(gl_, GL_ELEMENT_ARRAY_BUFFER, index_ebo_, mesh.faces);
  gl_.BindVertexArray(0);
  vertex_count_ = mesh.positions.size() / 3;
  index_count_ = mesh.faces.size();
  // The faces change only when remeshing: a run's snapshots reuse the edge check (it walks every face).
  if (mesh.faces != checked_faces_) {
    checked_faces_ = mesh.faces;
    closed_faces_ = closed_and_oriented(mesh.faces);
  }
  closedness_ = closed_faces_ ? orientation(mesh) : Closedness::Open;
  box_min_ = glm::vec3(std::numeric_limits<float>::max());
  box_max_ = glm::vec3(std::numeric_limits<float>::lowest());
  for (std::size_t i = 0; i + 2 < mesh.positions.size(); i += 3) {
    const glm::vec3 p(mesh.positions[i], mesh.positions[i + 1], mesh.positions[i + 2]);
    box_min_ = glm::min(box_min_, p);
    box_max_ = glm::max(box_max_, p);
  }
  has_scalar_ = scalar_count_ == vertex_count_ && vertex_count_ > 0;
}

void MeshRenderer::upload_scalar(const std::vector<float>& values) {
  ++uploads_;
  buffer_data(gl_, GL_ARRAY_BUFFER, scalar_vbo_, values);
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);
  scalar_count_ = values.size();
  has_scalar_ = scalar_count_ == vertex_count_ && vertex_count_ > 0;
}

void MeshRenderer::upload_ghost(const MeshGeometry& mesh) {
  ++uploads_;
  check_geometry(mesh, "ghost");
  buffer_data(gl_, GL_ARRAY_BUFFER, ghost_vbo_, mesh.positions);
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);
  gl_.BindVertexArray(ghost_vao_);
  buffer_data(gl_, GL_ELEMENT_ARRAY_BUFFER, ghost_ebo_, mesh.faces);
  gl_.BindVertexArray(0);
  ghost_index_count_ = mesh.faces.size();
}

void MeshRenderer::upload_markers(const std::vector<Marker>& markers) {
  ++uploads_;
  static_assert(sizeof(Marker) == 7 * sizeof(float), "markers are uploaded as packed vec3 + vec4");
  buffer_data(gl_, GL_ARRAY_BUFFER, marker_vbo_, markers);
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);
  marker_count_ = markers.size();
}

void MeshRenderer::draw(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options) {
  if (viewport.width <= 0 || viewport.height <= 0) return;  // a minimized window or a collapsed panel
  gl_.Viewport(viewport.x, viewport.y, viewport.width, viewport.height);
  gl_.Scissor(viewport.x, viewport.y, viewport.width, viewport.height);
  gl_.Enable(GL_SCISSOR_TEST);  // the clear stays inside the viewport
  if (options.clear) {
    gl_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl_.DepthMask(GL_TRUE);
    gl_.ClearColor(options.background.r, options.background.g, options.background.b, 1.0f);
    gl_.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
  gl_.Enable(GL_DEPTH_TEST);
  gl_.DepthFunc(GL_LESS);
  gl_.DepthMask(GL_TRUE);
  gl_.Disable(GL_BLEND);
  gl_.Disable(GL_CULL_FACE);  // open meshes show their inside

  culled_last_draw_ = false;
  if (index_count_ > 0 && (options.show_mesh || options.wireframe)) draw_faces(view_projection, viewport, options);
  if (options.ghost && ghost_index_count_ > 0) draw_ghost(view_projection, viewport, options);
  if (options.markers && marker_count_ > 0) draw_markers(view_projection, options);
  restore_state();
}

unsigned MeshRenderer::surface_program(int mode, bool wire) {
  unsigned& program = surface_programs_[mode][wire ? 1 : 0];
  if (program == 0) {
    std::string defines = "#define MODE " + std::to_string(mode) + "\n";
    if (wire) defines += "#define WIRE\n";
    program = build_program(gl_, {"surface.vert", "surface.frag", wire ? "wire.geom" : "", defines});
  }
  return program;
}

namespace {

// Everything a draw's pixels depend on besides the buffers (see draw()).
std::vector<float> layer_key(std::uint64_t uploads, const glm::mat4& m, const Viewport& v, const DrawOptions& o) {
  std::vector<float> key{static_cast<float>(uploads & 0xffffffu), static_cast<float>(uploads >> 24),
                         static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.width),
                         static_cast<float>(v.height)};
  key.insert(key.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
  const float flags[] = {static_cast<float>(o.surface), o.show_mesh ? 1.0f : 0.0f, o.wireframe ? 1.0f : 0.0f,
                         o.ghost ? 1.0f : 0.0f,          o.markers ? 1.0f : 0.0f,   static_cast<float>(o.colormap),
                         o.heat_min,                     o.heat_max,                o.marker_size};
  key.insert(key.end(), std::begin(flags), std::end(flags));
  for (const float* c : {glm::value_ptr(o.wire_color), glm::value_ptr(o.background)}) key.insert(key.end(), c, c + 3);
  key.insert(key.end(), glm::value_ptr(o.ghost_color), glm::value_ptr(o.ghost_color) + 4);
  return key;
}

}  // namespace

void MeshRenderer::draw_cached(const glm::mat4& view_projection, const Viewport& viewport,
                               const DrawOptions& options) {
  if (!options.clear) return draw(view_projection, viewport, options);  // the layer would hide what lies under it
  const bool drew = layer_.show(viewport.x, viewport.y, viewport.width, viewport.height,
                                layer_key(uploads_, view_projection, viewport, options),
                                [&] { draw(view_projection, viewport, options); });
  cached_draws_ += drew ? 1 : 0;
}

void MeshRenderer::set_surface_uniforms(unsigned program, const glm::mat4& view_projection, const Viewport& viewport,
                                        const DrawOptions& options) {
  gl_.UseProgram(program);
  gl_.UniformMatrix4fv(uniform(gl_, program, "u_view_projection"), 1, GL_FALSE, glm::value_ptr(view_projection));
  const glm::vec4 eye = eye_from_view_projection(view_projection);
  gl_.Uniform4f(uniform(gl_, program, "u_eye"), eye.x, eye.y, eye.z, eye.w);
  gl_.Uniform1i(uniform(gl_, program, "u_colormap"), 0);
  const float span = options.heat_max - options.heat_min;
  gl_.Uniform2f(uniform(gl_, program, "u_heat_range"), options.heat_min,
                std::abs(span) > 1e-20f ? 1.0f / span : 0.0f);  // a flat range maps to the low end
  const glm::vec4& g = options.ghost_color;
  gl_.Uniform4f(uniform(gl_, program, "u_ghost_color"), g.r, g.g, g.b, g.a);
  const glm::vec3& w = options.wire_color;
  gl_.Uniform3f(uniform(gl_, program, "u_wire_color"), w.r, w.g, w.b);
  // Absent from the program without wire.geom: location -1 is ignored.
  gl_.Uniform2f(uniform(gl_, program, "u_viewport_size"), static_cast<float>(viewport.width),
                static_cast<float>(viewport.height));
}

void MeshRenderer::bind_mesh_attributes(bool heatmap) {
  gl_.BindVertexArray(mesh_vao_);
  // Constant attributes are context state, not VAO state: set them every draw.
  if (has_colors_) {
    gl_.EnableVertexAttribArray(kColor);
  } else {
    gl_.DisableVertexAttribArray(kColor);
    gl_.VertexAttrib3f(kColor, kNoColorGrey, kNoColorGrey, kNoColorGrey);
  }
  if (heatmap && has_scalar_) {
    gl_.EnableVertexAttribArray(kScalar);
  } else {
    gl_.DisableVertexAttribArray(kScalar);
    gl_.VertexAttrib1f(kScalar, 0.0f);
  }
}

void MeshRenderer::use_colormap(Colormap map) {
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindTexture(GL_TEXTURE_2D, colormap_texture_);
  if (map != loaded_colormap_) {
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, 256, 1, 0, GL_RGB, GL_FLOAT, colormap_table(map).data());
    loaded_colormap_ = map;
  }
}

void MeshRenderer::draw_faces(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options) {
  // Without a scalar for every vertex the heatmap would be meaningless: grey.
  const bool heatmap = options.surface == Surface::Heatmap && has_scalar_;
  const int mode = heatmap ? kModeHeatmap : options.surface == Surface::Colors ? kModeColors : kModeGrey;
  const GLsizei count = static_cast<GLsizei>(index_count_);
  if (options.show_mesh) {
    // The wireframe is part of the face pass (wire.geom): one pass, no lines.
    set_surface_uniforms(surface_program(mode, options.wireframe), view_projection, viewport, options);
    if (heatmap) use_colormap(options.colormap);
    bind_mesh_attributes(heatmap);
    // Opaque faces of a closed mesh hide its other side: llvmpipe's time
    // goes to rasterizing tiny triangles, and culling skips half of them.
    const unsigned hidden = options.cull_closed ? hidden_side(view_projection) : 0;
    if (hidden != 0) {
      gl_.Enable(GL_CULL_FACE);
      gl_.CullFace(hidden);
    }
    culled_last_draw_ = hidden != 0;
    gl_.DrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    gl_.Disable(GL_CULL_FACE);
    return;
  }
  culled_last_draw_ = false;  // the wires of the far side show where no face hides them
  // Wires alone: a depth-only pass (pushed back) hides the edges of faces
  // behind, then the wires blend over what is already there.
  set_surface_uniforms(surface_program(mode, false), view_projection, viewport, options);
  bind_mesh_attributes(false);
  gl_.ColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  gl_.Enable(GL_POLYGON_OFFSET_FILL);
  gl_.PolygonOffset(1.0f, 1.0f);
  gl_.DrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  gl_.Disable(GL_POLYGON_OFFSET_FILL);
  gl_.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  set_surface_uniforms(surface_program(kModeWireOnly, true), view_projection, viewport, options);
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.DepthFunc(GL_LEQUAL);
  gl_.DepthMask(GL_FALSE);
  gl_.DrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  gl_.DepthMask(GL_TRUE);
  gl_.DepthFunc(GL_LESS);
  gl_.Disable(GL_BLEND);
}

void MeshRenderer::draw_ghost(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options) {
  set_surface_uniforms(surface_program(kModeGhost, false), view_projection, viewport, options);
  gl_.BindVertexArray(ghost_vao_);
  gl_.DisableVertexAttribArray(kColor);
  gl_.DisableVertexAttribArray(kScalar);
  // Translucent after the opaque faces: tested against their depth, writing
  // none, so the ghost never hides what lies behind it. Back faces culled so
  // a closed ghost is one even layer instead of two overlapping ones.
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.DepthMask(GL_FALSE);
  gl_.Enable(GL_CULL_FACE);
  gl_.CullFace(GL_BACK);
  gl_.DrawElements(GL_TRIANGLES, static_cast<GLsizei>(ghost_index_count_), GL_UNSIGNED_INT, nullptr);
  gl_.Disable(GL_CULL_FACE);
  gl_.DepthMask(GL_TRUE);
}

void MeshRenderer::draw_markers(const glm::mat4& view_projection, const DrawOptions& options) {
  gl_.UseProgram(marker_program_);
  gl_.UniformMatrix4fv(uniform(gl_, marker_program_, "u_view_projection"), 1, GL_FALSE,
                       glm::value_ptr(view_projection));
  gl_.Uniform1f(uniform(gl_, marker_program_, "u_point_size"), options.marker_size);
  gl_.BindVertexArray(marker_vao_);
  // On top of everything: a split or collapse behind the surface is still
  // worth seeing while watching a remesh.
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.Enable(GL_PROGRAM_POINT_SIZE);
  gl_.DrawArrays(GL_POINTS, 0, static_cast<GLsizei>(marker_count_));
  gl_.Disable(GL_PROGRAM_POINT_SIZE);
}

unsigned MeshRenderer::hidden_side(const glm::mat4& view_projection) const {
  if (closedness_ == Closedness::Open) return 0;
  // Only seen from outside: the whole box in front of the near plane (clip
  // z > -w) keeps the camera outside and the near plane from opening the mesh.
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 p((corner & 1) ? box_max_.x : box_min_.x, (corner & 2) ? box_max_.y : box_min_.y,
                      (corner & 4) ? box_max_.z : box_min_.z);
    const glm::vec4 clip = view_projection * glm::vec4(p, 1.0f);
    if (clip.z + clip.w <= 0.0f) return 0;
  }
  return closedness_ == Closedness::Outward ? GL_BACK : GL_FRONT;
}

void MeshRenderer::restore_state() {
  // What ImGuiRenderer (and a plain frame) expect: blending on with straight
  // alpha, no depth, no scissor, nothing bound.
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.Disable(GL_CULL_FACE);
  gl_.DepthMask(GL_TRUE);
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.BindVertexArray(0);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  gl_.UseProgram(0);
}

}  // namespace r3m::viewer
