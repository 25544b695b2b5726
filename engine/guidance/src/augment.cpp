#include "r3m/guidance/augment.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>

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

// grid_sample's grid for `homographies` (output pixel -> input pixel) and,
// per output pixel, the bilinear weight that falls inside the input: what
// grid-sampling an all-ones image gives, without sampling one. One pass over
// the pixels; neither needs a gradient (the homographies are constants).
void homography_grid(const at::Tensor& homographies, int64_t height, int64_t width, at::Tensor& grid,
                     at::Tensor& inside) {
  const int64_t batch = homographies.size(0);
  grid = at::empty({batch, height, width, 2}, at::kFloat);
  inside = at::empty({batch, 1, height, width}, at::kFloat);
  const at::Tensor h = homographies.to(at::kDouble).contiguous();
  const double* hp = h.data_ptr<double>();
  float* g = grid.data_ptr<float>();
  float* in = inside.data_ptr<float>();
  // The weight of the two taps along one axis that land inside [0, n-1].
  auto axis_weight = [](float coordinate, int64_t n) {
    const float lo = std::floor(coordinate), t = coordinate - lo;
    const auto i = static_cast<int64_t>(lo);
    return (i >= 0 && i < n ? 1.0f - t : 0.0f) + (i + 1 >= 0 && i + 1 < n ? t : 0.0f);
  };
  at::parallel_for(0, batch * height, 16, [&](int64_t begin, int64_t end) {
    for (int64_t row = begin; row < end; ++row) {
      const double* m = hp + 9 * (row / height);
      const auto y = static_cast<double>(row % height);
      for (int64_t col = 0; col < width; ++col) {
        const auto x = static_cast<double>(col);
        const double w = m[6] * x + m[7] * y + m[8];
        const double u = (m[0] * x + m[1] * y + m[2]) / w, v = (m[3] * x + m[4] * y + m[5]) / w;
        // align_corners=false: pixel centers at (2 i + 1) / n - 1.
        const auto gx = static_cast<float>((2 * u + 1) / static_cast<double>(width) - 1);
        const auto gy = static_cast<float>((2 * v + 1) / static_cast<double>(height) - 1);
        const int64_t at = row * width + col;
        g[2 * at] = gx;
        g[2 * at + 1] = gy;
        // grid_sample's unnormalization of the same float grid value.
        const float ix = ((gx + 1.0f) * static_cast<float>(width) - 1.0f) / 2.0f;
        const float iy = ((gy + 1.0f) * static_cast<float>(height) - 1.0f) / 2.0f;
        in[at] = axis_weight(ix, width) * axis_weight(iy, height);
      }
    }
  });
}

}  // namespace

at::Tensor warp_homography(const at::Tensor& images, const at::Tensor& homographies, double fill) {
  check_images(images);
  if (homographies.dim() != 3 || homographies.size(0) != images.size(0) || homographies.size(1) != 3 ||
      homographies.size(2) != 3)
    throw InputError("warp_homography takes one 3x3 homography per image [B,3,3], B = " +
                     std::to_string(images.size(0)));
  at::Tensor grid, inside;
  homography_grid(homographies, images.size(2), images.size(3), grid, inside);
  const at::Tensor warped = at::grid_sampler(images, grid, /*bilinear*/ 0, /*zeros*/ 0, false);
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
