#pragma once
/// Perspective cameras on an orbit around the origin, as batches of tensors.
/// Conventions (OpenGL): camera space looks down -z with +y up; clip space is
/// P * V * [p,1]; NDC x right, y up, z in [-1,1] from near to far.
#include <ATen/core/Tensor.h>

namespace r3m {

/// Perspective projection parameters.
struct PerspectiveOptions {
  double fov_y_deg = 60.0;  ///< vertical field of view in degrees (Text2Mesh: 60)
  double aspect = 1.0;      ///< width / height of the image
  double near = 0.1;        ///< near clipping distance, > 0
  double far = 10.0;        ///< far clipping distance, > near
};

/// A batch of B cameras.
struct Cameras {
  at::Tensor view;  ///< [B,4,4] float32 world -> camera (rigid)
  at::Tensor proj;  ///< [B,4,4] float32 camera -> clip
  at::Tensor eye;   ///< [B,3] float32 camera centers in world space

  /// Number of cameras.
  int64_t size() const { return view.size(0); }
  /// proj * view: [B,4,4] float32 world -> clip.
  at::Tensor mvp() const;
};

/// OpenGL perspective matrix [4,4] float64. Throws ConfigError on a fov outside
/// (0,180), aspect <= 0 or near/far not 0 < near < far.
at::Tensor perspective_matrix(const PerspectiveOptions& options);

/// Look-at view matrices [B,4,4] float64 for eyes `eye` ([B,3], any float
/// dtype) looking at the origin with up (0,1,0). Where the eye lies on the
/// y axis the camera x axis falls back to (1,0,0).
at::Tensor look_at_origin(const at::Tensor& eye);

/// Cameras at eye = r (cos e cos a, sin e, cos e sin a) looking at the origin,
/// up (0,1,0). `radius`, `elev`, `azim`: [B] tensors (radians), any float
/// dtype. Throws ConfigError on mismatched sizes or non-positive radii.
Cameras orbit_cameras(const at::Tensor& radius, const at::Tensor& elev, const at::Tensor& azim,
                      const PerspectiveOptions& options = {});

/// World points [V,3] -> homogeneous clip positions [B,V,4] under `mvp`
/// ([B,4,4]); differentiable with respect to both, dtype of `points`. One
/// kernel when `mvp` needs no gradient (the render path), a matmul otherwise.
at::Tensor to_clip_space(const at::Tensor& points, const at::Tensor& mvp);

}  // namespace r3m
