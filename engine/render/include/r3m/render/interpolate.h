#pragma once
/// Differentiable interpolation of per-vertex attributes over rasterized faces.
#include <ATen/core/Tensor.h>

#include "r3m/render/rasterize.h"

namespace r3m {

/// out[b,y,x] = sum_k bary[b,y,x,k] * attr[faces[f,k]] with f = face_id[b,y,x];
/// 0 at background. `attr`: [V,C] (shared by all views) or [B,V,C], same
/// float dtype as `raster.bary`. Returns [B,H,W,C]. Gradients reach `attr` and
/// `raster.bary` (hence the clip positions). Deterministic for a fixed thread
/// count. Throws InputError on mismatched shapes or dtypes.
at::Tensor interpolate(const at::Tensor& attr, const RasterOutput& raster, const at::Tensor& faces);

/// Per-face attributes at each pixel (flat): out[b,y,x] = face_attr[face_id[b,y,x]],
/// 0 at background. `face_attr`: [F,C] float; `face_id`: [B,H,W] int64.
/// Returns [B,H,W,C]; the gradient reaches `face_attr` (summed in a fixed
/// order, unlike index_select's backward, which is also slow on the CPU).
at::Tensor gather_face_attributes(const at::Tensor& face_attr, const at::Tensor& face_id);

}  // namespace r3m
