#include "r3m/nsf/displacement.h"

#include <ATen/ATen.h>

#include <cmath>
#include <string>

#include "r3m/core/errors.h"

namespace r3m {

double normal_weight(int64_t iteration, double r) {
  if (!(r > 0.0 && r < 1.0)) throw ConfigError("displacement schedule r must be in (0,1), got " + std::to_string(r));
  if (iteration < 1) throw ConfigError("iterations count from 1, got " + std::to_string(iteration));
  return std::pow(1.0 - r, static_cast<double>(iteration - 1) / 100.0);
}

at::Tensor blend_displacement(const at::Tensor& d, const at::Tensor& normals, double lambda) {
  if (d.dim() != 2 || d.size(1) != 3 || !d.sizes().equals(normals.sizes())) {
    throw InputError("displacements and normals must both be [n,3]");
  }
  const at::Tensor along_normal = (d * normals).sum(1, /*keepdim=*/true) * normals;
  return lambda * along_normal + (1.0 - lambda) * d;
}

}  // namespace r3m
