#include "gl/offscreen_context.h"

#include <GL/osmesa.h>

#include <string>

namespace r3m::viewer {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA8, bottom-up, owned by us and drawn into by OSMesa
};

namespace {

// A 3.3 core request: Mesa answers with its highest core version (4.5 on
// llvmpipe). The depth buffer is what MeshRenderer needs; stencil is unused.
OSMesaContext create_core_context() {
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  OSMesaContext context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (context == nullptr)
    throw GlError("OSMesaCreateContextAttribs failed: no OpenGL 3.3 core context (is libosmesa6 Mesa >= 17?)");
  return context;
}

}  // namespace

OffscreenContext::OffscreenContext(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw GlError("offscreen context size must be in [1,16384]^2, got " + std::to_string(width) + "x" +
                  std::to_string(height));
  width_ = width;
  height_ = height;
  impl_->buffer.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
  impl_->context = create_core_context();
  try {
    make_current();
    gl_ = GlApi::load(OSMesaGetProcAddress);
  } catch (...) {
    OSMesaDestroyContext(impl_->context);
    throw;
  }
}

OffscreenContext::~OffscreenContext() {
  if (impl_ && impl_->context != nullptr) OSMesaDestroyContext(impl_->context);
}

void OffscreenContext::make_current() {
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw GlError("OSMesaMakeCurrent failed for the " + std::to_string(width_) + "x" + std::to_string(height_) +
                  " offscreen context");
}

std::vector<std::uint8_t> OffscreenContext::read_rgb() const {
  gl_.Finish();  // llvmpipe renders asynchronously
  return read_pixels_rgb(gl_, width_, height_);
}

}  // namespace r3m::viewer
