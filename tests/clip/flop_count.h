#pragma once
// Matmul FLOP counts of the CLIP image encoder and the style field, and the
// matmul throughput of the same process: the benchmarks' FLOP floors.
#include <ATen/ATen.h>

#include <algorithm>
#include <chrono>

#include "r3m/clip/model.h"
#include "r3m/nsf/style_field.h"

namespace r3m::testing {

/// One image through the vision tower, forward + backward to the input. The
/// backward does one matmul per linear layer (no weight gradients) and two
/// per attention product, so it costs about the forward again.
inline double clip_image_flops(const clip::ClipHParams& h) {
  const double grid = static_cast<double>(h.image_resolution / h.vision_patch_size);
  const double t = grid * grid + 1, w = static_cast<double>(h.vision_width);
  const double patch = 2.0 * (t - 1) * w * 3.0 * static_cast<double>(h.vision_patch_size * h.vision_patch_size);
  const double linears = 2.0 * t * w * 12.0 * w, products = 4.0 * t * t * w;
  const double forward =
      patch + static_cast<double>(h.vision_layers) * (linears + products) + 2.0 * w * static_cast<double>(h.embed_dim);
  const double backward = patch + static_cast<double>(h.vision_layers) * (linears + 2 * products) +
                          2.0 * w * static_cast<double>(h.embed_dim);
  return forward + backward;
}

/// One vertex through the style field, forward + backward: weight gradients
/// and input gradients of every layer but the first (the encoding is fixed).
inline double nsf_vertex_flops(const NsfOptions& o) {
  const double w = static_cast<double>(o.width), in = 3.0 + 2.0 * static_cast<double>(o.fourier_features);
  const double forward = 2.0 * (in * w + static_cast<double>(o.base_layers) * w * w +
                                2.0 * (static_cast<double>(o.head_layers) * w * w + 3.0 * w));
  return 3.0 * forward - 2.0 * in * w;
}

/// GFLOP/s of the encoder's dominant product, [750,768] x [768,3072], in
/// `dtype` on the current thread count (best of a few runs over ~0.3 s).
inline double matmul_gflops(at::ScalarType dtype) {
  const at::Tensor a = at::randn({750, 768}).to(dtype);
  const at::Tensor b = at::randn({768, 3072}).to(dtype);
  at::Tensor c = at::matmul(a, b);  // warm-up
  double best = 1e9;
  for (int run = 0; run < 8; ++run) {
    const auto start = std::chrono::steady_clock::now();
    at::mm_out(c, a, b);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return 2.0 * 750 * 768 * 3072 / best / 1e9;
}

}  // namespace r3m::testing
