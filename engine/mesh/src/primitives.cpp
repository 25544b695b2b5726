#include "r3m/mesh/primitives.h"

#include <cmath>
#include <map>
#include <string>

#include "r3m/core/errors.h"

namespace r3m {

using Faces = std::vector<std::array<int, 3>>;

Mesh make_cube(float size) {
  const float h = size / 2;
  std::vector<Vec3> p;
  for (int i = 0; i < 8; ++i) p.emplace_back(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h);
  // Two triangles per side, counter-clockwise seen from outside.
  const Faces faces = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                       {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return Mesh::from_arrays(p, faces);
}

namespace {

// Each edge's midpoint is created once and shared by both faces.
int midpoint(int a, int b, std::vector<Vec3>& p, std::map<std::pair<int, int>, int>& cache) {
  const auto key = std::minmax(a, b);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  p.push_back(((p[a] + p[b]) * 0.5f).normalized());
  return cache[key] = static_cast<int>(p.size() - 1);
}

}  // namespace

Mesh make_icosphere(int level, float radius) {
  if (level < 0 || level > 8) throw ConfigError("icosphere level must be in [0, 8], got " + std::to_string(level));
  const float t = (1.f + std::sqrt(5.f)) / 2.f;
  std::vector<Vec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& q : p) q.normalize();
  Faces faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> cache;
    Faces finer;
    finer.reserve(faces.size() * 4);
    for (const auto& [a, b, c] : faces) {
      const int ab = midpoint(a, b, p, cache), bc = midpoint(b, c, p, cache), ca = midpoint(c, a, p, cache);
      finer.insert(finer.end(), {{a, ab, ca}, {b, bc, ab}, {c, ca, bc}, {ab, bc, ca}});
    }
    faces.swap(finer);
  }
  for (auto& q : p) q *= radius;
  return Mesh::from_arrays(p, faces);
}

Mesh make_cylinder(int segments, int rings, float radius, float height) {
  if (segments < 3) throw ConfigError("cylinder segments must be >= 3, got " + std::to_string(segments));
  if (rings < 1) throw ConfigError("cylinder rings must be >= 1, got " + std::to_string(rings));
  std::vector<Vec3> p;
  Faces faces;
  const float two_pi = 6.28318530718f;
  for (int r = 0; r <= rings; ++r) {
    const float y = -height / 2 + height * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float a = two_pi * static_cast<float>(s) / static_cast<float>(segments);
      p.emplace_back(radius * std::cos(a), y, -radius * std::sin(a));
    }
  }
  auto ring_vertex = [segments](int r, int s) { return r * segments + (s % segments); };
  for (int r = 0; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      const int a = ring_vertex(r, s), b = ring_vertex(r, s + 1), c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
      faces.push_back({a, b, d});
      faces.push_back({a, d, c});
    }
  }
  const int bottom = static_cast<int>(p.size());
  p.emplace_back(0.f, -height / 2, 0.f);
  const int top = static_cast<int>(p.size());
  p.emplace_back(0.f, height / 2, 0.f);
  for (int s = 0; s < segments; ++s) {
    faces.push_back({bottom, ring_vertex(0, s + 1), ring_vertex(0, s)});
    faces.push_back({top, ring_vertex(rings, s), ring_vertex(rings, s + 1)});
  }
  return Mesh::from_arrays(p, faces);
}

}  // namespace r3m
