#pragma once
// Texel-center rasterization of 2D triangles in texel coordinates, shared by
// the atlas's overlap check and the baker so both see exactly the same texels.
// A texel (x, y) is covered when its center (x + 0.5, y + 0.5) is inside;
// centers on an edge go to one side only (the edge's direction decides), so
// triangles sharing an edge never both cover a texel. In double, the edge
// functions of float inputs below 2^20 are exact, so the two triangles of a
// shared edge compute exactly opposite values.
#include <algorithm>
#include <array>
#include <cmath>

namespace r3m::texel {

using Point = std::array<double, 2>;

inline double edge(const Point& a, const Point& b, double x, double y) {
  return (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
}

// Owns centers on it when the edge runs "down" or exactly "left".
inline bool owns_ties(const Point& a, const Point& b) { return b[1] > a[1] || (b[1] == a[1] && b[0] < a[0]); }

/// Calls visit(x, y, w0, w1, w2) for every covered texel inside [0,width) x
/// [0,height), with the barycentric weights of a, b, c. Zero-area triangles
/// cover nothing.
template <typename Visit>
void rasterize_triangle(Point a, Point b, Point c, int width, int height, Visit&& visit) {
  double area = edge(a, b, c[0], c[1]);
  if (area == 0) return;
  const bool flipped = area < 0;  // one orientation below; both triangles of an edge flip alike
  if (flipped) std::swap(b, c), area = -area;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a[0], b[0], c[0]}) - 0.5)));
  const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a[0], b[0], c[0]}) - 0.5)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a[1], b[1], c[1]}) - 0.5)));
  const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a[1], b[1], c[1]}) - 0.5)));
  const bool tie_bc = owns_ties(b, c), tie_ca = owns_ties(c, a), tie_ab = owns_ties(a, b);
  for (int y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5;
      double wa = edge(b, c, px, py), wb = edge(c, a, px, py), wc = edge(a, b, px, py);
      if (wa < 0 || wb < 0 || wc < 0) continue;
      if ((wa == 0 && !tie_bc) || (wb == 0 && !tie_ca) || (wc == 0 && !tie_ab)) continue;
      if (flipped) std::swap(wb, wc);
      visit(x, y, wa / area, wb / area, wc / area);
    }
  }
}

/// Barycentric weights of (x, y) for a, b, c, outside the triangle too
/// (negative there: a linear extrapolation). Zero-area triangles give (1,0,0).
inline std::array<double, 3> barycentric(const Point& a, const Point& b, const Point& c, double x, double y) {
  const double area = edge(a, b, c[0], c[1]);
  if (area == 0) return {1, 0, 0};
  return {edge(b, c, x, y) / area, edge(c, a, x, y) / area, edge(a, b, x, y) / area};
}

/// Euclidean distance from (x, y) to the closed triangle a, b, c (0 inside).
inline double distance_to_triangle(const Point& a, const Point& b, const Point& c, double x, double y) {
  const auto w = barycentric(a, b, c, x, y);
  if (w[0] >= 0 && w[1] >= 0 && w[2] >= 0 && edge(a, b, c[0], c[1]) != 0) return 0;
  auto to_segment = [x, y](const Point& p, const Point& q) {
    const double dx = q[0] - p[0], dy = q[1] - p[1], length2 = dx * dx + dy * dy;
    const double t = length2 > 0 ? std::clamp(((x - p[0]) * dx + (y - p[1]) * dy) / length2, 0.0, 1.0) : 0.0;
    return std::hypot(x - p[0] - t * dx, y - p[1] - t * dy);
  };
  return std::min({to_segment(a, b), to_segment(b, c), to_segment(c, a)});
}

}  // namespace r3m::texel
