#pragma once
/// Silhouette gradients: analytic edge coverage between neighbouring pixels
/// across silhouette edges (in the spirit of nvdiffrast's antialias op), so
/// that the image changes continuously when a silhouette vertex moves.
#include <ATen/core/Tensor.h>

#include "r3m/render/rasterize.h"

namespace r3m {

/// For each face edge k (opposite vertex k, i.e. edge (v[k+1], v[k+2])) the
/// face on the other side, -1 for boundary and non-manifold edges.
struct EdgeTopology {
  at::Tensor opposite;  ///< [F,3] int64
};

/// Builds the edge topology of `faces` ([F,3] int64) in O(F). Depends only on
/// the faces: build it once per topology and reuse it across iterations.
EdgeTopology build_edge_topology(const at::Tensor& faces, int64_t n_vertices);

/// Antialiases `color` ([B,H,W,C], dtype of `clip`) at silhouette edges. For a
/// horizontal or vertical pixel pair with different faces, the nearer face's
/// edge crossing the segment between the pixel centers is found; when it is a
/// silhouette edge (boundary, or the neighbour faces the other way), the pixel
/// the edge partly covers is blended with its neighbour by the covered
/// fraction. Gradients reach `color` and `clip` ([B,V,4]), which must be the
/// tensor `raster` came from. Deterministic (independent of thread count).
at::Tensor antialias(const at::Tensor& color, const RasterOutput& raster, const at::Tensor& clip,
                     const at::Tensor& faces, const EdgeTopology& topology);

}  // namespace r3m
