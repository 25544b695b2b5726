#pragma once
/// X-Mesh's mesh evaluation score (MES): the mean over 24 fixed views of
/// 100 x cos(CLIP image embedding, CLIP text embedding), with the protocol of
/// X-Mesh's generate_multiviews.py / test_MSE.py (docs/evaluate.md).
#include <ATen/core/Tensor.h>
#include <array>
#include <string>
#include <vector>

#include "r3m/clip/clip.h"
#include "r3m/render/views.h"

namespace r3m {

struct MesOptions {
  std::vector<double> elev_deg{-30.0, 0.0, 30.0};  ///< outer loop of the views
  int64_t azimuths = 8;                            ///< 0, 360/n, ... degrees: inner loop
  double radius = 2.5;                             ///< camera distance, mesh in its unit bounding sphere
  double fov_deg = 45.0;                           ///< vertical field of view
  int64_t size = 0;                                ///< render edge in pixels; 0 = the model's input size
  std::array<double, 3> background{1.0, 1.0, 1.0};
};

/// The views, elevation-major (X-Mesh's itertools.product(elevs, azims)).
ViewSet mes_views(const MesOptions& options = {});

/// Moves `vertices` [n,3] into the unit bounding sphere the way X-Mesh's
/// MeshNormalizer does: centered at the vertex mean, farthest vertex at 1.
at::Tensor bounding_sphere_normalized(const at::Tensor& vertices);

/// Renders the mesh (colors [n,3] in [0,1], or undefined for grey 0.5) from
/// mes_views at `size` pixels, quantized to 8 bits as X-Mesh's saved PNGs
/// are (truncation, as PIL's ToPILImage does): [V,3,size,size] float32.
at::Tensor mes_renders(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors, int64_t size,
                       const MesOptions& options = {});

struct MesScore {
  double mean = 0;                ///< the MES
  std::vector<double> per_view;   ///< 100 cos per view, in mes_views order
};

/// Scores renders [V,3,H,W] against `prompt` with `clip`.
MesScore score_renders(const at::Tensor& renders, const clip::Clip& clip, const std::string& prompt);
/// The same for several prompts, encoding the renders once.
std::vector<MesScore> score_renders(const at::Tensor& renders, const clip::Clip& clip,
                                   const std::vector<std::string>& prompts);

/// options.size, or the model's input size when that is 0.
int64_t mes_render_size(const clip::Clip& clip, const MesOptions& options = {});

/// mes_renders at the model's input size (or options.size), then score_renders.
MesScore mesh_evaluation_score(const at::Tensor& vertices, const at::Tensor& faces, const at::Tensor& colors,
                               const clip::Clip& clip, const std::string& prompt, const MesOptions& options = {});

}  // namespace r3m
