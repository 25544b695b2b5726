#include "gl/gl_api.h"

#include <cstring>
#include <string>

namespace r3m::viewer {

GlApi GlApi::load(GetGlProc get_proc) {
  if (get_proc == nullptr) throw GlError("GlApi::load needs a GetProcAddress function, got null");
  GlApi api;
  // Each entry point is looked up by its full name; a missing one means the
  // context is older than 3.3 core or the loader belongs to another library.
#define R3M_GL_LOAD(type, name)                            \
  api.name = reinterpret_cast<type>(get_proc("gl" #name)); \
  if (api.name == nullptr)                                 \
    throw GlError("OpenGL entry point gl" #name " is missing (needs an OpenGL 3.3 core context)");
  R3M_GL_FUNCTIONS(R3M_GL_LOAD)
#undef R3M_GL_LOAD
  return api;
}

unsigned new_linear_texture(const GlApi& gl) {
  unsigned texture = 0;
  gl.GenTextures(1, &texture);
  gl.BindTexture(GL_TEXTURE_2D, texture);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return texture;
}

std::vector<std::uint8_t> read_pixels_rgb(const GlApi& gl, int width, int height) {
  if (width <= 0 || height <= 0)
    throw GlError("read_pixels_rgb needs a positive size, got " + std::to_string(width) + "x" + std::to_string(height));
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> bottom_up(row * static_cast<std::size_t>(height));
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);  // RGB rows are not 4-byte multiples
  gl.ReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  std::vector<std::uint8_t> top_down(bottom_up.size());
  for (int y = 0; y < height; ++y)
    std::memcpy(&top_down[static_cast<std::size_t>(y) * row],
                &bottom_up[static_cast<std::size_t>(height - 1 - y) * row], row);
  return top_down;
}

}  // namespace r3m::viewer
