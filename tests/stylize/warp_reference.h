#pragma once
// The composite that warp_homography replaced, as the reference its test
// compares with and its benchmark's same-run baseline: the sampling grid
// from a matmul, ATen's grid_sample, and the weight inside the image by
// grid-sampling an all-ones image.
#include <ATen/ATen.h>

namespace r3m::testing {

/// grid_sample's grid [B,H,W,2] (align_corners=false) for homographies
/// [B,3,3] (float64) mapping output pixel (x, y, 1) to input coordinates.
inline at::Tensor homography_grid(const at::Tensor& homographies, int64_t h, int64_t w) {
  const at::Tensor ys = at::arange(h, at::kDouble).view({h, 1}).expand({h, w});
  const at::Tensor xs = at::arange(w, at::kDouble).view({1, w}).expand({h, w});
  const at::Tensor mapped =
      at::matmul(at::stack({xs, ys, at::ones_like(xs)}, -1).view({1, -1, 3}), homographies.transpose(1, 2));
  const at::Tensor x = mapped.select(2, 0) / mapped.select(2, 2), y = mapped.select(2, 1) / mapped.select(2, 2);
  return at::stack({(2 * x + 1) / w - 1, (2 * y + 1) / h - 1}, -1).view({-1, h, w, 2}).to(at::kFloat);
}

/// Bilinear, zeros padding, plus `fill` times the weight that fell outside.
inline at::Tensor grid_sample_warp(const at::Tensor& images, const at::Tensor& grid, double fill) {
  const at::Tensor inside =
      at::grid_sampler(at::ones({images.size(0), 1, images.size(2), images.size(3)}), grid, 0, 0, false);
  return at::grid_sampler(images, grid, 0, 0, false) + (1 - inside) * fill;
}

}  // namespace r3m::testing
