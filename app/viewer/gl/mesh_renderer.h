#pragma once
/// Draws the current mesh into the bound framebuffer with the project's GLSL
/// (shaders/): lit stylized colors, grey geometry, the base mesh, a density
/// heatmap, a wireframe overlay, remesh markers and the input mesh as a
/// translucent ghost. The same code runs in the GLFW window and on OSMesa.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "gl/colormap.h"
#include "gl/gl_api.h"
#include "gl/layer_cache.h"

namespace r3m::viewer {

/// A triangle mesh as flat arrays (what one upload sends to the GPU).
struct MeshGeometry {
  std::vector<float> positions;      ///< 3 per vertex
  std::vector<float> colors;         ///< 3 per vertex in [0,1]; empty = grey
  std::vector<std::uint32_t> faces;  ///< 3 per triangle, counter-clockwise
};

/// What the faces show.
enum class Surface {
  Colors,   ///< stylized per-vertex colors, lit
  Grey,     ///< lit grey geometry (the displaced shape alone)
  Heatmap,  ///< per-vertex scalar through a colormap, lit lightly
};

/// A remesh marker: split, collapse or flip position with its color (alpha
/// fades markers of older passes).
struct Marker {
  glm::vec3 position{0.0f};
  glm::vec4 color{1.0f};
};

struct DrawOptions {
  Surface surface = Surface::Colors;
  bool show_mesh = true;   ///< draw the faces at all
  bool wireframe = false;  ///< dark edges over the faces
  bool ghost = false;      ///< the ghost mesh, translucent, after opaque faces
  bool markers = true;     ///< the uploaded markers as round points
  Colormap colormap = Colormap::Viridis;
  float heat_min = 0.0f, heat_max = 1.0f;  ///< scalar range mapped to the colormap ends
  float marker_size = 8.0f;                ///< point diameter in pixels
  glm::vec3 wire_color{0.08f, 0.08f, 0.1f};
  glm::vec4 ghost_color{0.55f, 0.65f, 0.85f, 0.25f};
  glm::vec3 background{0.16f, 0.17f, 0.2f};
  bool clear = true;  ///< clear color and depth of the viewport first
  /// Cull the hidden side of a closed, consistently oriented mesh seen from
  /// outside (the same picture, about half the triangles rasterized).
  bool cull_closed = true;
};

/// How a mesh is closed: every edge shared by exactly two faces that run it in
/// opposite directions. Outward: the faces are counter-clockwise seen from
/// outside (positive volume); Inward: clockwise; Open: anything else.
enum class Closedness { Open, Outward, Inward };
Closedness closedness(const MeshGeometry& mesh);

/// The viewport rectangle in framebuffer pixels, origin bottom-left (GL).
struct Viewport {
  int x = 0, y = 0, width = 1, height = 1;
};

class MeshRenderer {
 public:
  /// Compiles the shaders; the context of `gl` must be current. Throws GlError.
  explicit MeshRenderer(const GlApi& gl);
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  /// Replaces the mesh; buffers grow or shrink with the counts (remeshing).
  void upload_mesh(const MeshGeometry& mesh);
  /// Per-vertex heatmap scalar (one per uploaded vertex; else ignored).
  void upload_scalar(const std::vector<float>& values);
  /// The translucent comparison mesh (the input).
  void upload_ghost(const MeshGeometry& mesh);
  void upload_markers(const std::vector<Marker>& markers);

  /// Draws with world -> clip `view_projection` into `viewport`. Leaves GL
  /// state as the ImGui renderer expects (depth test off, no program bound).
  void draw(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options);

  /// As draw() (options.clear set); once a frame repeats the last one's
  /// uploads, matrix, viewport size and options, through an offscreen copy
  /// that is reused while they stay: the same pixels, a panel's frame costs a blit.
  void draw_cached(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options);
  /// How many draw_cached() calls drew the mesh (the others blitted).
  std::int64_t cached_draws() const { return cached_draws_; }
  /// Whether the last draw culled the mesh's hidden faces (see DrawOptions::cull_closed).
  bool culled_last_draw() const { return culled_last_draw_; }

  std::size_t vertex_count() const { return vertex_count_; }
  std::size_t face_count() const { return index_count_ / 3; }

 private:
  struct Program;
  /// The surface program of a mode (surface.frag's MODE), with or without wire.geom; built on first use.
  unsigned surface_program(int mode, bool wire);
  void set_surface_uniforms(unsigned program, const glm::mat4& view_projection, const Viewport& viewport,
                            const DrawOptions& options);
  void bind_mesh_attributes(bool heatmap);
  void use_colormap(Colormap map);
  void draw_faces(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options);
  void draw_ghost(const glm::mat4& view_projection, const Viewport& viewport, const DrawOptions& options);
  void draw_markers(const glm::mat4& view_projection, const DrawOptions& options);
  void restore_state();
  /// The face to cull for this camera (GL_BACK / GL_FRONT), or 0 when back faces could show.
  unsigned hidden_side(const glm::mat4& view_projection) const;

  const GlApi& gl_;
  // GL object names; see mesh_renderer.cpp for the layout.
  unsigned mesh_vao_ = 0, position_vbo_ = 0, color_vbo_ = 0, scalar_vbo_ = 0, index_ebo_ = 0;
  unsigned ghost_vao_ = 0, ghost_vbo_ = 0, ghost_ebo_ = 0;
  unsigned marker_vao_ = 0, marker_vbo_ = 0;
  unsigned colormap_texture_ = 0;
  static constexpr int kModes = 5;
  unsigned surface_programs_[kModes][2] = {};  // [mode][wire]; 0 = not built yet
  unsigned marker_program_ = 0;
  std::size_t vertex_count_ = 0, index_count_ = 0, ghost_index_count_ = 0, marker_count_ = 0;
  std::size_t scalar_count_ = 0;  // values in scalar_vbo_; used while it equals vertex_count_
  bool has_colors_ = false, has_scalar_ = false;
  Colormap loaded_colormap_ = Colormap::Viridis;
  std::uint64_t uploads_ = 0;  // counts upload_*(): what the buffers hold changed
  LayerCache layer_{gl_};
  std::int64_t cached_draws_ = 0;
  Closedness closedness_ = Closedness::Open;
  std::vector<std::uint32_t> checked_faces_;  // the faces closed_faces_ was found for
  bool closed_faces_ = false;
  glm::vec3 box_min_{0.0f}, box_max_{0.0f};  // the uploaded mesh's bounding box
  bool culled_last_draw_ = false;
};

}  // namespace r3m::viewer
