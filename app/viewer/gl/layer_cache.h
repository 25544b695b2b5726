#pragma once
/// An offscreen copy of one viewport's drawing, blitted into the bound
/// framebuffer again while its key (whatever the drawing depends on) is the
/// same. A software rasterizer (llvmpipe) spends most of a frame on a large
/// mesh, which a frame drawn for a panel hover need not spend.
#include <cstdint>
#include <functional>
#include <vector>

#include "gl/gl_api.h"

namespace r3m::viewer {

class LayerCache {
 public:
  explicit LayerCache(const GlApi& gl) : gl_(gl) {}
  ~LayerCache();
  LayerCache(const LayerCache&) = delete;
  LayerCache& operator=(const LayerCache&) = delete;

  /// Shows the drawing for `key`, which draw() makes inside (x, y, width,
  /// height) of the bound framebuffer. While the key changes from call to
  /// call (an orbit) draw() draws there directly, as without a cache; once a
  /// key repeats, it draws into the layer (a framebuffer with depth, as large
  /// as the rectangle's far corner, so every pixel is computed as in the
  /// window) and later calls with that key only copy the rectangle.
  /// Returns whether draw() ran.
  bool show(int x, int y, int width, int height, const std::vector<float>& key, const std::function<void()>& draw);
  /// Forgets the layer: the next show() draws.
  void invalidate() {
    key_.clear();
    previous_.clear();
  }

 private:
  void allocate(int width, int height);
  const GlApi& gl_;
  unsigned framebuffer_ = 0, color_ = 0, depth_ = 0;
  int width_ = 0, height_ = 0;
  std::vector<float> key_;       // what the layer holds (empty: nothing)
  std::vector<float> previous_;  // the last call's key
};

}  // namespace r3m::viewer
