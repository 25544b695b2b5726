#include "r3m/render/image_io.h"

#include <ATen/ATen.h>
#include <stb_image_write.h>

#include <string>

#include "r3m/core/atomic_file.h"
#include "r3m/core/errors.h"

namespace r3m {

namespace {

void append_bytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
}

}  // namespace

void write_png(const std::filesystem::path& path, const at::Tensor& image) {
  if (!image.defined() || image.dim() != 3 || (image.size(0) != 3 && image.size(0) != 4) || image.size(1) < 1 ||
      image.size(2) < 1 || !image.is_floating_point())
    throw InputError("write_png needs a float image [3,H,W] or [4,H,W] for " + path.string());
  const int channels = static_cast<int>(image.size(0));
  const at::Tensor hwc = (image.detach().to(at::kFloat).clamp(0, 1) * 255.0f + 0.5f)
                             .to(at::kByte)
                             .permute({1, 2, 0})
                             .contiguous();
  const int h = static_cast<int>(hwc.size(0)), w = static_cast<int>(hwc.size(1));
  std::string png;
  if (!stbi_write_png_to_func(append_bytes, &png, w, h, channels, hwc.data_ptr<uint8_t>(), channels * w))
    throw FileAccessError("could not encode the PNG for " + path.string());
  write_file_atomically(path, png);
}

}  // namespace r3m
