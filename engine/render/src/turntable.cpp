#include "r3m/render/turntable.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <string>
#include <vector>

#include "r3m/core/angles.h"
#include "r3m/core/errors.h"
#include "r3m/render/camera.h"

namespace r3m {

ViewSet turntable_views(const TurntableOptions& o) {
  if (o.frames < 1) throw ConfigError("a turntable needs at least 1 frame, got " + std::to_string(o.frames));
  if (!(o.radius > 0)) throw ConfigError("turntable radius must be > 0, got " + std::to_string(o.radius));
  if (!(o.fov_deg > 0 && o.fov_deg < 180))
    throw ConfigError("turntable field of view must be in (0, 180) degrees, got " + std::to_string(o.fov_deg));
  const at::Tensor step = at::arange(o.frames, at::kDouble) * (360.0 / static_cast<double>(o.frames));
  return {(step * kRadiansPerDegree).to(at::kFloat), at::full({o.frames}, o.elev_deg * kRadiansPerDegree, at::kFloat),
          at::full({o.frames}, o.radius, at::kFloat), false};
}

at::Tensor turntable_frames(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                            const TurntableOptions& options) {
  const ViewSet views = turntable_views(options);
  PerspectiveOptions perspective;
  perspective.fov_y_deg = options.fov_deg;
  at::NoGradGuard no_grad;
  const at::Tensor v = vertices.to(at::kFloat);
  const at::Tensor rgb = colors.defined() ? colors.to(at::kFloat) : at::full_like(v, 0.5);
  const Cameras cameras = orbit_cameras(views.radius, views.elev, views.azim, perspective);
  // A few frames per render call: the raster of all frames at once would
  // hold per-pixel ids and barycentrics for every frame.
  constexpr int64_t kFramesPerCall = 8;
  std::vector<at::Tensor> chunks;
  for (int64_t first = 0; first < options.frames; first += kFramesPerCall) {
    const int64_t count = std::min(kFramesPerCall, options.frames - first);
    const Cameras some{cameras.view.narrow(0, first, count), cameras.proj.narrow(0, first, count),
                       cameras.eye.narrow(0, first, count)};
    chunks.push_back(render(v, faces, rgb, some, options.render).image);
    if (options.progress && !options.progress(first + count)) return {};
  }
  return at::cat(chunks, 0);
}

}  // namespace r3m
