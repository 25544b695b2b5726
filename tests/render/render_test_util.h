#pragma once
// Helpers shared by the render tests: small meshes as tensors and cameras.
#include <ATen/ATen.h>

#include <vector>

#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/render/camera.h"

namespace r3m::test {

/// Clip positions [1,V,4] from NDC points (x, y, z) with w = 1 (an
/// orthographic "camera"), dtype `dtype`.
inline at::Tensor ndc_clip(const std::vector<std::array<double, 3>>& p, at::ScalarType dtype = at::kDouble) {
  at::Tensor t = at::ones({1, static_cast<int64_t>(p.size()), 4}, at::kDouble);
  for (size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) t[0][static_cast<int64_t>(i)][k] = p[i][k];
  return t.to(dtype);
}

inline at::Tensor faces_of(const std::vector<std::array<int64_t, 3>>& f) {
  at::Tensor t = at::empty({static_cast<int64_t>(f.size()), 3}, at::kLong);
  for (size_t i = 0; i < f.size(); ++i)
    for (int k = 0; k < 3; ++k) t[static_cast<int64_t>(i)][k] = f[i][k];
  return t;
}

/// Cameras on the orbit at the given (radius, elevation, azimuth) in degrees.
inline Cameras cams_deg(const std::vector<std::array<double, 3>>& rea, const PerspectiveOptions& po = {}) {
  const int64_t n = static_cast<int64_t>(rea.size());
  at::Tensor r = at::empty({n}, at::kDouble), e = at::empty({n}, at::kDouble), a = at::empty({n}, at::kDouble);
  const double deg = 3.14159265358979323846 / 180.0;
  for (int64_t i = 0; i < n; ++i) {
    r[i] = rea[i][0];
    e[i] = rea[i][1] * deg;
    a[i] = rea[i][2] * deg;
  }
  return orbit_cameras(r, e, a, po);
}

inline MeshTensors icosphere_tensors(int level, float radius = 0.5f) { return to_tensors(make_icosphere(level, radius)); }

}  // namespace r3m::test
