#include "r3m/guidance/augment.h"

#include <ATen/ATen.h>

#include <array>
#include <cmath>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

void check_images(const at::Tensor& images) {
  if (images.dim() != 4 || images.size(1) != 3 || images.scalar_type() != at::kFloat) {
    throw InputError("augmentations take float32 images [B,3,H,W]");
  }
}

int64_t uniform_int(std::mt19937_64& rng, int64_t lo, int64_t hi_exclusive) {
  return lo + static_cast<int64_t>(rng() % static_cast<uint64_t>(std::max<int64_t>(1, hi_exclusive - lo)));
}

double uniform_real(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

using Point = std::array<double, 2>;

// The homography that maps each `from` corner onto the `to` corner (8x8 solve).
at::Tensor homography(const std::array<Point, 4>& from, const std::array<Point, 4>& to) {
  at::Tensor a = at::zeros({8, 8}, at::kDouble), b = at::zeros({8}, at::kDouble);
  auto A = a.accessor<double, 2>();
  auto B = b.accessor<double, 1>();
  for (int i = 0; i < 4; ++i) {
    const auto [x, y] = from[i];
    const auto [u, v] = to[i];
    const double rows[2][8] = {{x, y, 1, 0, 0, 0, -u * x, -u * y}, {0, 0, 0, x, y, 1, -v * x, -v * y}};
    for (int k = 0; k < 8; ++k) {
      A[2 * i][k] = rows[0][k];
      A[2 * i + 1][k] = rows[1][k];
    }
    B[2 * i] = u;
    B[2 * i + 1] = v;
  }
  const at::Tensor h = at::linalg_solve(a, b);
  return at::cat({h, at::ones({1}, at::kDouble)}).view({3, 3});
}

}  // namespace

at::Tensor warp_homography(const at::Tensor& images, const at::Tensor& homographies, double fill) {
  check_images(images);
  const int64_t batch = images.size(0), height = images.size(2), width = images.size(3);
  const at::Tensor ys = at::arange(height, at::kDouble).view({height, 1}).expand({height, width});
  const at::Tensor xs = at::arange(width, at::kDouble).view({1, width}).expand({height, width});
  const at::Tensor pixels = at::stack({xs, ys, at::ones_like(xs)}, -1).view({1, -1, 3});  // [1,HW,3]
  const at::Tensor mapped = at::matmul(pixels, homographies.transpose(1, 2));               // [B,HW,3]
  const at::Tensor x = mapped.select(2, 0) / mapped.select(2, 2);
  const at::Tensor y = mapped.select(2, 1) / mapped.select(2, 2);
  // grid_sample with align_corners=false: pixel centers at (2 i + 1) / n - 1.
  const at::Tensor grid = at::stack({(2 * x + 1) / width - 1, (2 * y + 1) / height - 1}, -1)
                              .view({batch, height, width, 2})
                              .to(at::kFloat);
  const at::Tensor warped = at::grid_sampler(images, grid, /*bilinear*/ 0, /*zeros*/ 0, false);
  const at::Tensor inside = at::grid_sampler(at::ones({batch, 1, height, width}), grid, 0, 0, false);
  return warped + (1 - inside) * fill;
}

at::Tensor random_perspective(const at::Tensor& images, const PerspectiveAugmentOptions& options,
                              std::mt19937_64& rng) {
  check_images(images);
  const int64_t batch = images.size(0), height = images.size(2), width = images.size(3);
  const int64_t dw = static_cast<int64_t>(options.distortion * (width / 2));
  const int64_t dh = static_cast<int64_t>(options.distortion * (height / 2));
  const std::array<Point, 4> corners = {Point{0, 0}, Point{double(width - 1), 0},
                                        Point{double(width - 1), double(height - 1)}, Point{0, double(height - 1)}};
  std::vector<at::Tensor> hs;
  for (int64_t b = 0; b < batch; ++b) {
    if (uniform_real(rng, 0, 1) >= options.probability) {
      hs.push_back(at::eye(3, at::kDouble));
      continue;
    }
    // torchvision's corner sampling; the warped image shows corner i at moved[i].
    const std::array<Point, 4> moved = {
        Point{double(uniform_int(rng, 0, dw + 1)), double(uniform_int(rng, 0, dh + 1))},
        Point{double(uniform_int(rng, width - dw - 1, width)), double(uniform_int(rng, 0, dh + 1))},
        Point{double(uniform_int(rng, width - dw - 1, width)), double(uniform_int(rng, height - dh - 1, height))},
        Point{double(uniform_int(rng, 0, dw + 1)), double(uniform_int(rng, height - dh - 1, height))}};
    hs.push_back(homography(moved, corners));  // output pixel -> input pixel
  }
  return warp_homography(images, at::stack(hs), options.fill);
}

at::Tensor random_resized_crop(const at::Tensor& images, const CropAugmentOptions& options, std::mt19937_64& rng) {
  check_images(images);
  if (!(options.area_fraction > 0 && options.area_fraction <= 1)) {
    throw ConfigError("crop area_fraction must be in (0,1], got " + std::to_string(options.area_fraction));
  }
  const int64_t batch = images.size(0), height = images.size(2), width = images.size(3);
  std::vector<at::Tensor> hs;
  for (int64_t b = 0; b < batch; ++b) {
    const double ratio = std::exp(uniform_real(rng, std::log(3.0 / 4.0), std::log(4.0 / 3.0)));
    const double area = options.area_fraction * static_cast<double>(width * height);
    const double w = std::min<double>(width, std::sqrt(area * ratio));
    const double h = std::min<double>(height, std::sqrt(area / ratio));
    const double x0 = uniform_real(rng, 0, width - w), y0 = uniform_real(rng, 0, height - h);
    // Output pixel center (u + 0.5) / W of the crop -> input coordinate.
    const double sx = w / width, sy = h / height;
    hs.push_back(at::tensor({sx, 0.0, x0 + 0.5 * sx - 0.5, 0.0, sy, y0 + 0.5 * sy - 0.5, 0.0, 0.0, 1.0}, at::kDouble)
                     .view({3, 3}));
  }
  return warp_homography(images, at::stack(hs), 1.0);
}

}  // namespace r3m
