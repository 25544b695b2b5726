#include "gl/imgui_renderer.h"

#include <cstddef>
#include <cstdint>
#include <string>

#include "gl/shader_sources.h"

namespace r3m::viewer {

namespace {

unsigned texture_name(ImTextureID id) { return static_cast<unsigned>(reinterpret_cast<std::intptr_t>(id)); }
ImTextureID texture_id(unsigned name) { return reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(name)); }

// Pixel coordinates (origin top-left, y down) to clip space.
void ortho_projection(const ImDrawData* d, float out[16]) {
  const float l = d->DisplayPos.x, r = d->DisplayPos.x + d->DisplaySize.x;
  const float t = d->DisplayPos.y, b = d->DisplayPos.y + d->DisplaySize.y;
  const float m[16] = {2.0f / (r - l),
                       0.0f,
                       0.0f,
                       0.0f,  // column-major
                       0.0f,
                       2.0f / (t - b),
                       0.0f,
                       0.0f,  //
                       0.0f,
                       0.0f,
                       -1.0f,
                       0.0f,  //
                       (r + l) / (l - r),
                       (t + b) / (b - t),
                       0.0f,
                       1.0f};
  for (int i = 0; i < 16; ++i) out[i] = m[i];
}

}  // namespace

ImGuiRenderer::ImGuiRenderer(const GlApi& gl) : gl_(gl) {
  if (ImGui::GetCurrentContext() == nullptr) throw GlError("ImGuiRenderer needs a current ImGui context");
  program_ = build_program(gl_, "imgui.vert", "imgui.frag");
  projection_location_ = gl_.GetUniformLocation(program_, "u_projection");
  texture_location_ = gl_.GetUniformLocation(program_, "u_texture");

  gl_.GenVertexArrays(1, &vao_);
  gl_.GenBuffers(1, &vbo_);
  gl_.GenBuffers(1, &ebo_);
  gl_.BindVertexArray(vao_);
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  const GLsizei stride = sizeof(ImDrawVert);
  gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(ImDrawVert, pos)));
  gl_.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<const void*>(offsetof(ImDrawVert, uv)));
  gl_.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                          reinterpret_cast<const void*>(offsetof(ImDrawVert, col)));
  for (GLuint i = 0; i < 3; ++i) gl_.EnableVertexAttribArray(i);
  gl_.BindVertexArray(0);
  gl_.BindBuffer(GL_ARRAY_BUFFER, 0);

  ImGuiIO& io = ImGui::GetIO();
  io.BackendRendererName = "r3m_viewer_gl";
  // 16-bit indices with a base vertex per command: lists over 64k vertices work.
  io.BackendFlags |= ImGuiBackendFlags_RendererHasVtxOffset;
  upload_fonts();
}

ImGuiRenderer::~ImGuiRenderer() {
  // The ImGui context may be gone already (destroyed before the renderer).
  if (ImGui::GetCurrentContext() != nullptr) {
    ImGuiIO& io = ImGui::GetIO();
    if (io.Fonts->TexID == texture_id(font_texture_)) io.Fonts->SetTexID(nullptr);
    io.BackendRendererName = nullptr;
    io.BackendFlags &= ~ImGuiBackendFlags_RendererHasVtxOffset;
  }
  gl_.DeleteTextures(1, &font_texture_);
  gl_.DeleteBuffers(1, &vbo_);
  gl_.DeleteBuffers(1, &ebo_);
  gl_.DeleteVertexArrays(1, &vao_);
  gl_.DeleteProgram(program_);
}

void ImGuiRenderer::upload_fonts() {
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int width = 0, height = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &width, &height);
  if (font_texture_ == 0) font_texture_ = new_linear_texture(gl_);
  gl_.BindTexture(GL_TEXTURE_2D, font_texture_);
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, pixels);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  io.Fonts->SetTexID(texture_id(font_texture_));
}

void ImGuiRenderer::setup_state(const ImDrawData* draw_data, int fb_width, int fb_height) {
  gl_.Enable(GL_BLEND);
  gl_.BlendEquation(GL_FUNC_ADD);
  // Straight alpha for color; alpha accumulates coverage (for screenshots).
  gl_.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  gl_.Disable(GL_CULL_FACE);
  gl_.Disable(GL_DEPTH_TEST);
  gl_.Enable(GL_SCISSOR_TEST);
  gl_.PolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  gl_.Viewport(0, 0, fb_width, fb_height);
  float projection[16];
  ortho_projection(draw_data, projection);
  gl_.UseProgram(program_);
  gl_.Uniform1i(texture_location_, 0);
  gl_.UniformMatrix4fv(projection_location_, 1, GL_FALSE, projection);
  gl_.ActiveTexture(GL_TEXTURE0);
  gl_.BindVertexArray(vao_);
}

void ImGuiRenderer::render(const ImDrawData* draw_data) {
  if (draw_data == nullptr) return;
  const ImVec2 scale = draw_data->FramebufferScale;
  const int fb_width = static_cast<int>(draw_data->DisplaySize.x * scale.x);
  const int fb_height = static_cast<int>(draw_data->DisplaySize.y * scale.y);
  if (fb_width <= 0 || fb_height <= 0) return;                 // minimized
  if (ImGui::GetIO().Fonts->TexID == nullptr) upload_fonts();  // the atlas was rebuilt
  setup_state(draw_data, fb_width, fb_height);
  for (int n = 0; n < draw_data->CmdListsCount; ++n) render_list(draw_data, draw_data->CmdLists[n], fb_height);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.BindVertexArray(0);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  gl_.UseProgram(0);
}

void ImGuiRenderer::render_list(const ImDrawData* draw_data, const ImDrawList* list, int fb_height) {
  gl_.BindBuffer(GL_ARRAY_BUFFER, vbo_);
  gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(list->VtxBuffer.Size) * sizeof(ImDrawVert),
                 list->VtxBuffer.Data, GL_STREAM_DRAW);
  gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(list->IdxBuffer.Size) * sizeof(ImDrawIdx),
                 list->IdxBuffer.Data, GL_STREAM_DRAW);  // the VAO holds the element binding
  const ImVec2 origin = draw_data->DisplayPos, scale = draw_data->FramebufferScale;
  const GLenum index_type = sizeof(ImDrawIdx) == 2 ? GL_UNSIGNED_SHORT : GL_UNSIGNED_INT;
  for (int i = 0; i < list->CmdBuffer.Size; ++i) {
    const ImDrawCmd& cmd = list->CmdBuffer[i];
    if (cmd.UserCallback != nullptr) {
      if (cmd.UserCallback == ImDrawCallback_ResetRenderState) {
        setup_state(draw_data, static_cast<int>(draw_data->DisplaySize.x * scale.x), fb_height);
      } else {
        cmd.UserCallback(list, &cmd);
      }
      continue;
    }
    // The clip rectangle in framebuffer pixels, y flipped: GL's origin is bottom-left.
    const float x0 = (cmd.ClipRect.x - origin.x) * scale.x, y0 = (cmd.ClipRect.y - origin.y) * scale.y;
    const float x1 = (cmd.ClipRect.z - origin.x) * scale.x, y1 = (cmd.ClipRect.w - origin.y) * scale.y;
    if (x1 <= x0 || y1 <= y0) continue;
    gl_.Scissor(static_cast<int>(x0), static_cast<int>(static_cast<float>(fb_height) - y1), static_cast<int>(x1 - x0),
                static_cast<int>(y1 - y0));
    gl_.BindTexture(GL_TEXTURE_2D, texture_name(cmd.GetTexID()));
    gl_.DrawElementsBaseVertex(
        GL_TRIANGLES, static_cast<GLsizei>(cmd.ElemCount), index_type,
        reinterpret_cast<const void*>(static_cast<std::uintptr_t>(cmd.IdxOffset) * sizeof(ImDrawIdx)),
        static_cast<GLint>(cmd.VtxOffset));
  }
}

ImTextureID ImGuiRenderer::upload_rgb_texture(ImTextureID existing, int width, int height, const unsigned char* rgb) {
  if (width < 1 || height < 1 || rgb == nullptr)
    throw GlError("upload_rgb_texture needs a non-empty RGB8 image, got " + std::to_string(width) + "x" +
                  std::to_string(height));
  unsigned texture = texture_name(existing);
  GLint old_width = 0, old_height = 0;
  if (texture != 0) {
    gl_.BindTexture(GL_TEXTURE_2D, texture);
    gl_.GetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_WIDTH, &old_width);
    gl_.GetTexLevelParameteriv(GL_TEXTURE_2D, 0, GL_TEXTURE_HEIGHT, &old_height);
  } else {
    texture = new_linear_texture(gl_);
  }
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);  // RGB rows are not 4-byte multiples
  // Row 0 of `rgb` is the top; ImGui's uv (0,0) is the top-left, so rows go in as they are.
  if (old_width == width && old_height == height) {
    gl_.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rgb);
  } else {
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, width, height, 0, GL_RGB, GL_UNSIGNED_BYTE, rgb);
  }
  gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
  gl_.BindTexture(GL_TEXTURE_2D, 0);
  return texture_id(texture);
}

void ImGuiRenderer::delete_texture(ImTextureID texture) {
  const unsigned name = texture_name(texture);
  if (name != 0 && name != font_texture_) gl_.DeleteTextures(1, &name);
}

}  // namespace r3m::viewer
