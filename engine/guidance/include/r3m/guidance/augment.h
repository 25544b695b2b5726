#pragma once
/// Differentiable 2D augmentations of renders before CLIP (Text2Mesh):
/// a random perspective shift for the full set and a random resized crop for
/// the local set. Both resample bilinearly (grid_sample's taps, zeros padding
/// and a fill), so gradients reach the renders. Randomness comes from the
/// caller's generator (reproducible).
#include <ATen/core/Tensor.h>

#include <random>

namespace r3m {

/// torchvision RandomPerspective as Text2Mesh uses it.
struct PerspectiveAugmentOptions {
  double probability = 0.8;  ///< chance that an image is warped (Text2Mesh: 0.8)
  double distortion = 0.5;   ///< corner displacement as a fraction of half the image (0.5)
  double fill = 1.0;         ///< value of pixels warped in from outside (white)
};

/// images [B,3,H,W] float32 -> [B,3,H,W]; each image independently.
at::Tensor random_perspective(const at::Tensor& images, const PerspectiveAugmentOptions& options,
                              std::mt19937_64& rng);

/// torchvision RandomResizedCrop: a crop of `area_fraction` of the image with
/// aspect ratio log-uniform in [3/4, 4/3], resized back to the input size.
struct CropAugmentOptions {
  double area_fraction = 0.1;  ///< crop area / image area (Text2Mesh local views: 0.1)
};

/// images [B,3,H,W] float32 -> [B,3,H,W]; each image independently.
at::Tensor random_resized_crop(const at::Tensor& images, const CropAugmentOptions& options, std::mt19937_64& rng);

/// Resamples images [B,3,H,W] through per-image homographies [B,3,3]
/// (float64) that map output pixel centers (x, y, 1) to input pixel
/// coordinates; outside samples get `fill`.
at::Tensor warp_homography(const at::Tensor& images, const at::Tensor& homographies, double fill);

}  // namespace r3m
