#pragma once
/// An OSMesa OpenGL 3.3+ core context with its own color buffer: the viewer's
/// frames without a display (--screenshot, tests, benchmarks).
#include <cstdint>
#include <memory>
#include <vector>

#include "gl/gl_api.h"

namespace r3m::viewer {

class OffscreenContext {
 public:
  /// Creates and makes current a width x height context; throws GlError.
  OffscreenContext(int width, int height);
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  const GlApi& gl() const { return gl_; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Makes this context current on the calling thread.
  void make_current();
  /// The rendered frame as RGB8, rows top-down (after glFinish).
  std::vector<std::uint8_t> read_rgb() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  GlApi gl_;
  int width_ = 0, height_ = 0;
};

}  // namespace r3m::viewer
