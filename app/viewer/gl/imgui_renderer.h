#pragma once
/// Draws Dear ImGui's draw lists with the project's GL 3.3 core function
/// table. Debian's prebuilt OpenGL3 backend loads GL through GLX and cannot
/// initialise on OSMesa; this one works on both contexts.
#include <imgui.h>

#include "gl/gl_api.h"

namespace r3m::viewer {

class ImGuiRenderer {
 public:
  /// Builds the shader and uploads the current ImGui context's font atlas.
  explicit ImGuiRenderer(const GlApi& gl);
  ~ImGuiRenderer();
  ImGuiRenderer(const ImGuiRenderer&) = delete;
  ImGuiRenderer& operator=(const ImGuiRenderer&) = delete;

  /// Renders one frame's draw data over the bound framebuffer.
  void render(const ImDrawData* draw_data);

  /// An RGB8 texture (e.g. a CLIP view thumbnail) to show with ImGui::Image;
  /// replaced in place when the size matches.
  ImTextureID upload_rgb_texture(ImTextureID existing, int width, int height, const unsigned char* rgb);
  void delete_texture(ImTextureID texture);

 private:
  void upload_fonts();
  void setup_state(const ImDrawData* draw_data, int fb_width, int fb_height);
  void render_list(const ImDrawData* draw_data, const ImDrawList* list, int fb_height);

  const GlApi& gl_;
  unsigned program_ = 0, vao_ = 0, vbo_ = 0, ebo_ = 0, font_texture_ = 0;
  int projection_location_ = -1, texture_location_ = -1;
};

}  // namespace r3m::viewer
