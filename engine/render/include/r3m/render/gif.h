#pragma once
/// Animated GIF output (turntables): frames share one 256-color palette.
#include <ATen/core/Tensor.h>

#include <filesystem>
#include <string>

namespace r3m {

struct GifOptions {
  int delay_cs = 8;  ///< time per frame in hundredths of a second (GIF's unit); 8 = 12.5 fps
  bool loop = true;  ///< repeat forever (the NETSCAPE2.0 extension)
};

/// Writes `frames` ([N,3,H,W] float, clamped to [0,1]) as an animated GIF,
/// atomically. The palette is a median cut of all frames' colors, so a
/// turntable keeps its colors steady from frame to frame. Throws InputError
/// on a wrong shape or option and FileAccessError when the file cannot be written.
void write_gif(const std::filesystem::path& path, const at::Tensor& frames, const GifOptions& options = {});

/// The same GIF in memory.
std::string encode_gif(const at::Tensor& frames, const GifOptions& options = {});

}  // namespace r3m
