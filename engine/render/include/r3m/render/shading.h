#pragma once
/// Shading helpers: face normals and spherical-harmonic lighting (DIB-R /
/// Text2Mesh's flat SH shading). Plain differentiable tensor ops.
#include <ATen/core/Tensor.h>

#include <array>

namespace r3m {

/// Nine SH lighting coefficients (bands 0..2); Text2Mesh's default.
using ShCoefficients = std::array<double, 9>;
inline constexpr ShCoefficients kDefaultSh = {1, 1, 1, 1, 0, 0, 0, 0, 0};

/// Unit face normals [F,3] (counter-clockwise winding, right hand) of
/// `vertices` [V,3] float and `faces` [F,3] int64; degenerate faces give ~0.
at::Tensor face_normals(const at::Tensor& vertices, const at::Tensor& faces);

/// SH irradiance of unit normals `normals` [...,3] -> [...]:
/// L = c0 Y00 + c1 Y1(nx) + c2 Y1(ny) + c3 Y1(nz) + band-2 terms, with
/// Y00 = 0.28209479 and Y1 = 0.48860251 (so the default gives
/// 0.28209479 + 0.48860251 (nx + ny + nz)).
at::Tensor sh_lighting(const at::Tensor& normals, const ShCoefficients& coefficients = kDefaultSh);

/// Fused flat SH shading and compositing (one pass forward, one backward):
/// n = rotation[b] * normals[b,y,x] (camera space), L = sh_lighting(n), and
/// out = clamp(clamp(rgb,0,1) * L, 0, 1) where face_id >= 0, else background.
/// `rgb`, `normals`: [B,H,W,3] float (same dtype); `rotation`: [B,3,3] world ->
/// camera (no gradient); `face_id`: [B,H,W] int64. Returns [B,H,W,3];
/// gradients reach `rgb` and `normals`.
at::Tensor shade_sh(const at::Tensor& rgb, const at::Tensor& normals, const at::Tensor& rotation,
                    const at::Tensor& face_id, const std::array<double, 3>& background,
                    const ShCoefficients& coefficients = kDefaultSh);

}  // namespace r3m
