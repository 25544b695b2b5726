#pragma once
/// The displacement schedule of paper Eq. 2-3: early iterations move vertices
/// along their normals, later ones freely in 3D.
#include <ATen/core/Tensor.h>

#include <cstdint>

namespace r3m {

/// lambda_i = (1 - r)^((i - 1) / 100), i the 1-based iteration; r in (0,1).
/// Throws ConfigError for r outside (0,1) or i < 1.
double normal_weight(int64_t iteration, double r = 0.4);

/// delta = lambda (d . n) n + (1 - lambda) d, row-wise. d, normals: [n,3]
/// float32 (normals unit length); returns [n,3].
at::Tensor blend_displacement(const at::Tensor& d, const at::Tensor& normals, double lambda);

}  // namespace r3m
