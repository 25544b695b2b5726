// Preprocessing. The prompt path mirrors torchvision's Resize(n, BICUBIC) +
// CenterCrop on a PIL image; the render path stays inside autograd.
#include "r3m/clip/preprocess.h"

#include <ATen/ATen.h>
#include <stb_image.h>

#include <cmath>
#include <memory>

#include "r3m/core/errors.h"

namespace r3m::clip {

namespace {

constexpr double kMean[3] = {0.48145466, 0.4578275, 0.40821073};
constexpr double kStd[3] = {0.26862954, 0.26130258, 0.27577711};

double cubic(double x) {
  constexpr double a = -0.5;  // PIL's bicubic constant
  x = std::fabs(x);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return (((x - 5.0) * x + 8.0) * x - 4.0) * a;
  return 0.0;
}

// [out, in] resampling matrix of PIL's separable filter along one axis.
at::Tensor resample_matrix(int64_t in, int64_t out) {
  const double scale = static_cast<double>(in) / static_cast<double>(out);
  const double filter_scale = std::max(scale, 1.0);
  const double support = 2.0 * filter_scale;
  at::Tensor m = at::zeros({out, in}, at::kDouble);
  auto acc = m.accessor<double, 2>();
  for (int64_t i = 0; i < out; ++i) {
    const double center = (static_cast<double>(i) + 0.5) * scale;
    const auto lo = std::max<int64_t>(0, static_cast<int64_t>(center - support + 0.5));
    const auto hi = std::min<int64_t>(in, static_cast<int64_t>(center + support + 0.5));
    double total = 0.0;
    for (int64_t j = lo; j < hi; ++j) total += cubic((static_cast<double>(j) - center + 0.5) / filter_scale);
    for (int64_t j = lo; j < hi; ++j)
      acc[i][j] = total != 0.0 ? cubic((static_cast<double>(j) - center + 0.5) / filter_scale) / total : 0.0;
  }
  return m;
}

}  // namespace

at::Tensor normalize_images(const at::Tensor& images) {
  if (images.dim() != 4 || images.size(1) != 3)
    throw InputError("images must be [B,3,H,W], got rank " + std::to_string(images.dim()));
  const auto opts = images.options().requires_grad(false);
  const at::Tensor mean = at::tensor(at::ArrayRef<double>(kMean, 3), opts.dtype(at::kDouble)).to(images.scalar_type());
  const at::Tensor std = at::tensor(at::ArrayRef<double>(kStd, 3), opts.dtype(at::kDouble)).to(images.scalar_type());
  return (images - mean.view({1, 3, 1, 1})) / std.view({1, 3, 1, 1});
}

at::Tensor prepare_renders(const at::Tensor& images, int64_t resolution) {
  if (images.dim() != 4 || images.size(1) != 3 || !at::isFloatingType(images.scalar_type()))
    throw InputError("renders must be float [B,3,H,W], got " + std::to_string(images.dim()) + "-d " +
                     std::string(c10::toString(images.scalar_type())));
  at::Tensor x = images.to(at::kFloat);
  if (x.size(2) != resolution || x.size(3) != resolution)
    x = at::upsample_bilinear2d(x, {resolution, resolution}, /*align_corners=*/false);
  return normalize_images(x);
}

at::Tensor read_image_rgb(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileNotFoundError("image " + path.string() + " does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw NotAFileError(path.string() + " is not a regular file");
  int w = 0, h = 0, channels = 0;
  std::unique_ptr<stbi_uc, decltype(&stbi_image_free)> pixels(stbi_load(path.c_str(), &w, &h, &channels, 3),
                                                              &stbi_image_free);
  if (!pixels)
    throw ParseError("image " + path.string() + " cannot be decoded (" + stbi_failure_reason() +
                     "); use a PNG or JPEG file");
  return at::from_blob(pixels.get(), {h, w, 3}, at::kByte).clone();
}

at::Tensor resize_bicubic(const at::Tensor& image, int64_t out_h, int64_t out_w) {
  const at::Tensor x = image.to(at::kDouble);
  if (x.size(0) == out_h && x.size(1) == out_w) return x.to(at::kFloat);  // PIL returns a copy
  const at::Tensor rows = resample_matrix(x.size(0), out_h), cols = resample_matrix(x.size(1), out_w);
  // PIL resamples horizontally first and rounds to uint8 between the passes.
  at::Tensor horizontal = at::einsum("wj,hjc->hwc", {cols, x}).round().clamp(0, 255);
  return at::einsum("hi,iwc->hwc", {rows, horizontal}).round().clamp(0, 255).to(at::kFloat);
}

at::Tensor load_image_prompt(const std::filesystem::path& path, int64_t resolution) {
  const at::Tensor rgb = read_image_rgb(path);
  const int64_t h = rgb.size(0), w = rgb.size(1);
  // torchvision: the short side becomes `resolution`, the long side is truncated.
  const int64_t new_h = h <= w ? resolution : resolution * h / w;
  const int64_t new_w = h <= w ? resolution * w / h : resolution;
  const at::Tensor resized = resize_bicubic(rgb, new_h, new_w);
  const auto top = static_cast<int64_t>(std::nearbyint((new_h - resolution) / 2.0));
  const auto left = static_cast<int64_t>(std::nearbyint((new_w - resolution) / 2.0));
  const at::Tensor crop = resized.slice(0, top, top + resolution).slice(1, left, left + resolution);
  return normalize_images((crop / 255.0).permute({2, 0, 1}).unsqueeze(0).contiguous());
}

}  // namespace r3m::clip
