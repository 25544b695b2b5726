#include "gl/layer_cache.h"

#include <algorithm>
#include <string>

namespace r3m::viewer {

LayerCache::~LayerCache() {
  if (framebuffer_ == 0) return;
  gl_.DeleteFramebuffers(1, &framebuffer_);
  const unsigned buffers[] = {color_, depth_};
  gl_.DeleteRenderbuffers(2, buffers);
}

void LayerCache::allocate(int width, int height) {
  if (framebuffer_ == 0) {
    gl_.GenFramebuffers(1, &framebuffer_);
    gl_.GenRenderbuffers(1, &color_);
    gl_.GenRenderbuffers(1, &depth_);
  }
  gl_.BindRenderbuffer(GL_RENDERBUFFER, color_);
  gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, depth_);
  gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  gl_.BindRenderbuffer(GL_RENDERBUFFER, 0);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_);
  gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = gl_.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw GlError("viewport layer framebuffer incomplete (status " + std::to_string(status) + ")");
  width_ = width;
  height_ = height;
  key_.clear();
}

bool LayerCache::show(int x, int y, int width, int height, const std::vector<float>& key,
                      const std::function<void()>& draw) {
  if (width <= 0 || height <= 0) return false;
  const int right = x + width, top = y + height;
  const bool held = right <= width_ && top <= height_ && !key.empty() && key == key_;
  if (!held && key != previous_) {  // changing every frame: a layer would be drawn and never reused
    previous_ = key;
    draw();
    return true;
  }
  GLint target = 0;  // the caller's framebuffer (0: the window's or OSMesa's)
  gl_.GetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target);
  if (!held) {
    if (right > width_ || top > height_) allocate(std::max(right, width_), std::max(top, height_));
    gl_.BindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
    draw();
    key_ = key;
  }
  gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, framebuffer_);
  gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<unsigned>(target));
  gl_.Disable(GL_SCISSOR_TEST);  // a blit is scissored
  gl_.BlitFramebuffer(x, y, right, top, x, y, right, top, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, static_cast<unsigned>(target));
  return !held;
}

}  // namespace r3m::viewer
