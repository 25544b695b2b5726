#pragma once
/// PNG output of rendered images.
#include <ATen/core/Tensor.h>

#include <filesystem>

namespace r3m {

/// Writes `image` ([3,H,W] float, values clamped to [0,1], row 0 at the top)
/// as an 8-bit RGB PNG, atomically; [4,H,W] as RGBA (straight alpha). Throws InputError on a wrong shape and
/// FileAccessError when the file cannot be written.
void write_png(const std::filesystem::path& path, const at::Tensor& image);

}  // namespace r3m
