#include "gl/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace r3m::viewer {

namespace {

// Published key colors, evenly spaced from the low to the high end, as
// 0xRRGGBB: viridis and magma at t = i/9 (van der Walt & Smith's maps as the
// R viridis package lists ten steps), coolwarm at t = i/8 (Moreland's
// diverging map: blue, near-white grey, red). Between keys the tables
// interpolate linearly in RGB, which stays within a few 1/255 of the
// perceptually-uniform originals at this spacing.
constexpr std::uint32_t kViridisKeys[] = {0x440154, 0x482878, 0x3e4a89, 0x31688e, 0x26828e,
                                          0x1f9e89, 0x35b779, 0x6dcd59, 0xb4de2c, 0xfde725};
constexpr std::uint32_t kMagmaKeys[] = {0x000004, 0x180f3e, 0x451077, 0x721f81, 0x9f2f7f,
                                        0xcd4071, 0xf1605d, 0xfd9567, 0xfec98d, 0xfcfdbf};
constexpr std::uint32_t kCoolwarmKeys[] = {0x3b4cc0, 0x6282ea, 0x8db0fe, 0xb8d0f9, 0xdddddd,
                                           0xf5c4ad, 0xf49a7b, 0xde604d, 0xb40426};

std::array<float, 3> unpack(std::uint32_t rgb) {
  return {static_cast<float>((rgb >> 16) & 0xff) / 255.0f, static_cast<float>((rgb >> 8) & 0xff) / 255.0f,
          static_cast<float>(rgb & 0xff) / 255.0f};
}

template <std::size_t N>
ColormapTable build_table(const std::uint32_t (&keys)[N]) {
  static_assert(N >= 2, "a colormap needs two key colors at least");
  ColormapTable table{};
  const float segments = static_cast<float>(N - 1);
  for (std::size_t i = 0; i < table.size(); ++i) {
    const float x = static_cast<float>(i) / 255.0f * segments;
    const std::size_t k = std::min(static_cast<std::size_t>(x), N - 2);
    const float f = x - static_cast<float>(k);
    const std::array<float, 3> a = unpack(keys[k]), b = unpack(keys[k + 1]);
    for (int c = 0; c < 3; ++c) table[i][c] = a[c] + (b[c] - a[c]) * f;
  }
  return table;
}

}  // namespace

const ColormapTable& colormap_table(Colormap map) {
  // Built once on first use; function-local statics are thread-safe.
  static const ColormapTable viridis = build_table(kViridisKeys);
  static const ColormapTable magma = build_table(kMagmaKeys);
  static const ColormapTable coolwarm = build_table(kCoolwarmKeys);
  switch (map) {
    case Colormap::Magma:
      return magma;
    case Colormap::Coolwarm:
      return coolwarm;
    case Colormap::Viridis:
      break;
  }
  return viridis;
}

std::array<float, 3> colormap_color(Colormap map, float t) {
  const ColormapTable& table = colormap_table(map);
  const float x = std::isfinite(t) ? std::clamp(t, 0.0f, 1.0f) * 255.0f : 0.0f;
  const std::size_t i = std::min(static_cast<std::size_t>(x), table.size() - 2);
  const float f = x - static_cast<float>(i);
  std::array<float, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = table[i][c] + (table[i + 1][c] - table[i][c]) * f;
  return out;
}

}  // namespace r3m::viewer
