#pragma once
/// Image preprocessing for CLIP: differentiable resizing of renders, CLIP's
/// normalization, and the reference preprocessing of image prompts read from
/// PNG/JPEG (bicubic resize of the short side, center crop).
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <filesystem>

namespace r3m::clip {

/// (x - mean) / std with CLIP's channel statistics; images [B,3,H,W] float32
/// in [0,1] -> same shape. Differentiable.
at::Tensor normalize_images(const at::Tensor& images);

/// Renders [B,3,H,W] float32 in [0,1] -> CLIP input [B,3,R,R] float32:
/// bilinear resize (align_corners false) when H,W != R, then normalization.
/// Differentiable with respect to `images`.
at::Tensor prepare_renders(const at::Tensor& images, int64_t resolution);

/// Reads a PNG/JPEG image prompt and applies the reference preprocessing:
/// bicubic resize (PIL-style, antialiased when shrinking) of the short side to
/// `resolution`, center crop, [0,1] scaling, normalization -> [1,3,R,R]
/// float32. Throws FileNotFoundError, ParseError (not a decodable image).
at::Tensor load_image_prompt(const std::filesystem::path& path, int64_t resolution);

/// Decodes a PNG/JPEG into [H,W,3] uint8 (alpha dropped, grey expanded).
at::Tensor read_image_rgb(const std::filesystem::path& path);

/// Resizes [H,W,3] uint8 to [out_h,out_w,3] float32 in [0,255] with PIL's
/// bicubic filter (a = -0.5, support widened by the scale when shrinking).
at::Tensor resize_bicubic(const at::Tensor& image, int64_t out_h, int64_t out_w);

}  // namespace r3m::clip
