#pragma once
/// Colormaps for the density heatmap: 256-entry RGB tables (the shader looks
/// them up as a texture; the legend draws the same table).
#include <array>
#include <string_view>

namespace r3m::viewer {

enum class Colormap { Viridis, Magma, Coolwarm };

/// The three maps by display name, in enum order.
constexpr std::array<std::string_view, 3> kColormapNames{"viridis", "magma", "coolwarm"};

/// 256 RGB triples in [0,1], index 0 = low end.
using ColormapTable = std::array<std::array<float, 3>, 256>;
const ColormapTable& colormap_table(Colormap map);

/// The color of t in [0,1] (clamped), linearly interpolated.
std::array<float, 3> colormap_color(Colormap map, float t);

}  // namespace r3m::viewer
