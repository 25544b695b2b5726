#pragma once
/// Turntables: a mesh seen from evenly spaced azimuths around the up axis.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>

#include "r3m/render/renderer.h"
#include "r3m/render/views.h"

namespace r3m {

struct TurntableOptions {
  int64_t frames = 36;    ///< views at azimuths 0, 360/frames, ... degrees
  double elev_deg = 15;   ///< camera elevation: a little above, so the top shows
  double radius = 1.5;    ///< camera distance (the render command's, for a unit-box mesh)
  double fov_deg = 60;    ///< vertical field of view
  RenderOptions render;   ///< size, mode, background, antialiasing
  /// Called after each few frames with how many are done; returning false
  /// stops the turntable (a viewer's cancel). Empty: none.
  std::function<bool(int64_t frames_done)> progress;
};

/// The views, frame order. Throws ConfigError for frames < 1, radius <= 0 or
/// a field of view outside (0, 180).
ViewSet turntable_views(const TurntableOptions& options);

/// The frames [frames,3,H,W] float32 of `vertices` [n,3] with `colors` [n,3]
/// (undefined: grey 0.5). Undefined when options.progress stopped it.
at::Tensor turntable_frames(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                            const TurntableOptions& options = {});

}  // namespace r3m
