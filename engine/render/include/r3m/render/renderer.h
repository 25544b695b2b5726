#pragma once
/// The renderer the stylizer uses: transform, rasterize, interpolate vertex
/// colors, flat SH shading from the face normals of the given (displaced)
/// geometry, background compositing and optional silhouette antialiasing.
#include <ATen/core/Tensor.h>

#include <array>
#include <optional>

#include "r3m/render/antialias.h"
#include "r3m/render/camera.h"
#include "r3m/render/rasterize.h"
#include "r3m/render/shading.h"

namespace r3m {

/// What an image shows.
enum class RenderMode {
  Shaded,   ///< clamp(clamp(color,0,1) * SH(n_camera), 0, 1), differentiable
  Normals,  ///< camera-space face normal * 0.5 + 0.5, differentiable
  Depth,    ///< camera depth mapped to [0,1] per view (near = white), not differentiable
  FaceId,   ///< a distinct color per face id, not differentiable
};

/// Rendering parameters.
struct RenderOptions {
  int64_t size = 224;                          ///< square image edge H = W in pixels
  RenderMode mode = RenderMode::Shaded;        ///< what the image shows
  bool cull_backfaces = true;                  ///< Text2Mesh culls back faces
  bool perspective_correct = false;            ///< Text2Mesh uses screen-space barycentrics
  bool antialias = true;                       ///< silhouette gradients; false = Text2Mesh-exact
  std::array<double, 3> background{1, 1, 1};   ///< background color (Text2Mesh demos: white)
  ShCoefficients sh = kDefaultSh;              ///< SH lighting coefficients
};

/// Images and the raster they came from.
struct RenderResult {
  at::Tensor image;    ///< [B,3,H,W] dtype of vertices, values in [0,1]
  RasterOutput raster; ///< per-pixel face ids, barycentrics, depth
};

/// Renders `vertices` [V,3] float32/float64 with `faces` [F,3] int64 and
/// per-vertex `colors` [V,3] (same dtype; undefined means grey 0.5) from
/// `cameras`. Gradients reach vertices and colors. `topology` is the edge
/// topology of `faces` (built here when absent and antialias is on).
RenderResult render(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                    const Cameras& cameras, const RenderOptions& options,
                    const std::optional<EdgeTopology>& topology = std::nullopt);

}  // namespace r3m
