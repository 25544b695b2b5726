#include "r3m/guidance/augment.h"

#include <ATen/ATen.h>
#include <ATen/Parallel.h>
#include <torch/csrc/autograd/custom_function.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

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

// One output pixel's bilinear taps: the offsets in the input plane of the
// pixel at (x0, y0) and of its right, lower and lower-right neighbours, and
// their weights. A tap outside the input (grid_sample's zeros padding) has
// weight 0 and an offset clamped into the plane, so no loop needs a branch.
struct Taps {
  std::array<std::int32_t, 4> offset;
  std::array<float, 4> w;
};

Taps* taps_of(const at::Tensor& bytes) { return reinterpret_cast<Taps*>(bytes.data_ptr()); }

// floor(x) for x > -2 (what taps_at clamps to): a cast of a positive value,
// which GCC inlines; std::floor is a libm call without SSE4.1.
inline float floor_above_minus_two(float x) { return static_cast<float>(static_cast<std::int32_t>(x + 2.0f)) - 2.0f; }

// grid_sample's bilinear taps (align_corners=false) for an input pixel
// position (u, v), through its float grid value, so both agree to rounding
// (`inverse_width` = 1 / width: a multiply, not a divide, per pixel).
Taps taps_at(double u, double v, double inverse_width, double inverse_height, int64_t height, int64_t width) {
  const auto gx = static_cast<float>((2 * u + 1) * inverse_width - 1);
  const auto gy = static_cast<float>((2 * v + 1) * inverse_height - 1);
  float ix = ((gx + 1.0f) * static_cast<float>(width) - 1.0f) / 2.0f;
  float iy = ((gy + 1.0f) * static_cast<float>(height) - 1.0f) / 2.0f;
  // Far outside (or not finite): every tap is outside; keeps the int cast defined.
  if (!(ix > -2.0f && ix < static_cast<float>(width) + 1.0f)) ix = -2.0f;
  if (!(iy > -2.0f && iy < static_cast<float>(height) + 1.0f)) iy = -2.0f;
  const float x0 = floor_above_minus_two(ix), y0 = floor_above_minus_two(iy), x1 = x0 + 1, y1 = y0 + 1;
  const auto x = static_cast<std::int32_t>(x0), y = static_cast<std::int32_t>(y0);
  const auto inside = [](std::int32_t i, int64_t n) { return i >= 0 && i < n; };
  const auto clamp = [](std::int32_t i, int64_t n) {
    return std::clamp<std::int32_t>(i, 0, static_cast<std::int32_t>(n - 1));
  };
  const std::array<float, 4> w = {(x1 - ix) * (y1 - iy), (ix - x0) * (y1 - iy), (x1 - ix) * (iy - y0),
                                  (ix - x0) * (iy - y0)};
  Taps t{};
  for (int k = 0; k < 4; ++k) {
    const std::int32_t tx = x + k % 2, ty = y + k / 2;
    t.w[k] = inside(tx, width) && inside(ty, height) ? w[k] : 0.0f;
    t.offset[k] = static_cast<std::int32_t>(clamp(ty, height) * width + clamp(tx, width));
  }
  return t;
}

// One output row's taps through homography m (output pixel -> input pixel).
void row_taps(const double* m, double y, int64_t height, int64_t width, Taps* out) {
  const double inverse_width = 1.0 / static_cast<double>(width), inverse_height = 1.0 / static_cast<double>(height);
  for (int64_t col = 0; col < width; ++col) {
    const auto x = static_cast<double>(col);
    const double r = 1.0 / (m[6] * x + m[7] * y + m[8]);
    out[col] = taps_at((m[0] * x + m[1] * y + m[2]) * r, (m[3] * x + m[4] * y + m[5]) * r, inverse_width,
                       inverse_height, height, width);
  }
}

// grid_sample (bilinear, zeros padding) plus `fill` times the weight that
// fell outside, forward and backward in one pass each over the pixels:
// ATen's composite took a grid, a second grid_sample for the inside weight
// and three elementwise passes, and its backward ran on one image per thread.
class HomographyWarp : public torch::autograd::Function<HomographyWarp> {
 public:
  static at::Tensor forward(torch::autograd::AutogradContext* ctx, const at::Tensor& images,
                            const at::Tensor& homographies, double fill) {
    const at::Tensor in = images.contiguous();
    const int64_t batch = in.size(0), channels = in.size(1), height = in.size(2), width = in.size(3);
    const at::Tensor h = homographies.to(at::kDouble).contiguous();
    const at::Tensor tap_bytes = at::empty({batch * height * width * static_cast<int64_t>(sizeof(Taps))}, at::kByte);
    at::Tensor out = at::empty_like(in);
    const double* hp = h.data_ptr<double>();
    const float* src = in.data_ptr<float>();
    float* dst = out.data_ptr<float>();
    Taps* taps = taps_of(tap_bytes);
    const int64_t plane = height * width;
    const auto fill_value = static_cast<float>(fill);
    at::parallel_for(0, batch * height, 8, [&](int64_t begin, int64_t end) {
      for (int64_t row = begin; row < end; ++row) {
        const int64_t b = row / height, y = row % height;
        Taps* t = taps + row * width;
        row_taps(hp + 9 * b, static_cast<double>(y), height, width, t);
        for (int64_t c = 0; c < channels; ++c) {
          const float* s = src + (b * channels + c) * plane;
          float* d = dst + (b * channels + c) * plane + y * width;
          for (int64_t x = 0; x < width; ++x) {
            const Taps& p = t[x];
            d[x] = fill_value * (1.0f - (p.w[0] + p.w[1] + p.w[2] + p.w[3])) + p.w[0] * s[p.offset[0]] +
                   p.w[1] * s[p.offset[1]] + p.w[2] * s[p.offset[2]] + p.w[3] * s[p.offset[3]];
          }
        }
      }
    });
    ctx->saved_data["taps"] = tap_bytes;
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const at::Tensor tap_bytes = ctx->saved_data["taps"].toTensor();
    const Taps* taps = taps_of(tap_bytes);
    const at::Tensor g = grads[0].contiguous();  // the output's shape, which is the input's
    at::Tensor grad = at::zeros_like(g);
    const int64_t channels = g.size(1), plane = g.size(2) * g.size(3);
    const float* gp = g.data_ptr<float>();
    float* out = grad.data_ptr<float>();
    // One plane per task: the taps of different output pixels overlap.
    at::parallel_for(0, g.size(0) * channels, 1, [&](int64_t begin, int64_t end) {
      for (int64_t bc = begin; bc < end; ++bc) {
        const Taps* t = taps + (bc / channels) * plane;
        const float* gs = gp + bc * plane;
        float* d = out + bc * plane;
        for (int64_t p = 0; p < plane; ++p) {
          for (int k = 0; k < 4; ++k) d[t[p].offset[k]] += t[p].w[k] * gs[p];
        }
      }
    });
    return {grad, at::Tensor(), at::Tensor()};
  }
};

}  // namespace

at::Tensor warp_homography(const at::Tensor& images, const at::Tensor& homographies, double fill) {
  check_images(images);
  if (homographies.dim() != 3 || homographies.size(0) != images.size(0) || homographies.size(1) != 3 ||
      homographies.size(2) != 3)
    throw InputError("warp_homography takes one 3x3 homography per image [B,3,3], B = " +
                     std::to_string(images.size(0)));
  if (images.size(2) * images.size(3) > std::numeric_limits<std::int32_t>::max())
    throw InputError("warp_homography takes images of at most 2^31 pixels (its taps are 32-bit offsets)");
  return HomographyWarp::apply(images, homographies, fill);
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
