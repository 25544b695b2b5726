#pragma once
/// Differentiable hard rasterization on the CPU. Visibility is a z-buffer with
/// exact fixed-point coverage (pixel centers, top-left fill rule: no cracks and
/// no double coverage on shared edges); barycentrics are differentiable with
/// respect to the clip positions (interior gradients). Silhouette gradients
/// are a separate op (antialias.h).
#include <ATen/core/Tensor.h>

namespace r3m {

/// Rasterization parameters.
struct RasterizeOptions {
  int64_t height = 224;              ///< image rows H (row 0 is the top)
  int64_t width = 224;               ///< image columns W
  bool cull_backfaces = true;        ///< drop faces clockwise in NDC (Text2Mesh: true)
  bool perspective_correct = false;  ///< perspective-correct barycentrics (Text2Mesh: screen-space)
  int64_t tile_size = 32;            ///< square tile edge in pixels for binning and parallelism
};

/// Per-pixel rasterization result. Background pixels have face_id -1,
/// barycentrics 0 and depth 0.
struct RasterOutput {
  at::Tensor face_id;  ///< [B,H,W] int64 index into faces, -1 for background
  at::Tensor bary;     ///< [B,H,W,3] clip dtype, weights of the face's 3 vertices
  at::Tensor depth;    ///< [B,H,W] clip dtype, camera-space depth (clip w), not differentiable
};

/// Checks rasterizer inputs and throws InputError naming the tensor:
/// `clip` [B,V,4] float32/float64, `faces` [F,3] int64 with indices in [0,V).
void check_raster_inputs(const at::Tensor& clip, const at::Tensor& faces, const RasterizeOptions& options);

/// Kernel layer (no autograd): rasterizes clip positions [B,V,4] with faces
/// [F,3] int64. Faces with a vertex at w <= 0 (crossing the camera plane) or
/// projecting far outside the image (beyond a guard band of 2^18 pixels) are
/// skipped; pixels outside the depth range [-1,1] are not covered.
RasterOutput rasterize_forward(const at::Tensor& clip, const at::Tensor& faces, const RasterizeOptions& options);

/// Kernel layer: gradient of a loss with respect to `clip` ([B,V,4]) given its
/// gradient with respect to `raster.bary` ([B,H,W,3]). The z column is 0.
at::Tensor rasterize_backward(const at::Tensor& grad_bary, const at::Tensor& clip, const at::Tensor& faces,
                              const RasterOutput& raster, const RasterizeOptions& options);

/// Autograd op: rasterize_forward whose `bary` carries gradients to `clip`.
RasterOutput rasterize(const at::Tensor& clip, const at::Tensor& faces, const RasterizeOptions& options);

}  // namespace r3m
