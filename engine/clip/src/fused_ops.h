#pragma once
// Elementwise CLIP ops fused into one pass forward and one backward (ATen
// composes QuickGELU from 3 kernels forward and 5 backward).
#include <ATen/core/Tensor.h>

namespace r3m::clip::detail {

/// x * sigmoid(1.702 x), float32 or bfloat16 (math in fp32), differentiable
/// with respect to x; same shape and dtype as x.
at::Tensor quick_gelu(const at::Tensor& x);

}  // namespace r3m::clip::detail
