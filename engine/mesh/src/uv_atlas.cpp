// UV atlas: charts grown by normal cone, projected on their seed's plane
// (area stretch <= 1 / cos(cone) by construction), packed on shelves at the
// largest scale that fits, and split_chart where a projection folds over itself.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>

#include "r3m/core/errors.h"
#include "r3m/mesh/texture_bake.h"
#include "texel_raster.h"

namespace r3m {

namespace {

using AtlasVec3d = OpenMesh::Vec3d;

struct AtlasFaces {
  std::vector<std::array<int, 3>> corners;  // rows of `positions`
  std::vector<AtlasVec3d> positions;
  std::vector<AtlasVec3d> normals;               // unit, (0,0,0) for a degenerate face
  std::vector<double> areas;
  std::vector<std::array<int, 3>> neighbors;  // across each edge, -1 on a boundary
};

AtlasFaces collect_atlas_faces(const Mesh& mesh) {
  const TriMesh& tri = mesh.tri();
  AtlasFaces out;
  std::vector<int> row(tri.n_vertices(), -1), face_row(tri.n_faces(), -1);
  for (auto v : tri.vertices()) {
    row[v.idx()] = static_cast<int>(out.positions.size());
    out.positions.push_back(OpenMesh::vector_cast<AtlasVec3d>(tri.point(v)));
  }
  for (auto f : tri.faces()) face_row[f.idx()] = static_cast<int>(out.corners.size()), out.corners.push_back({});
  for (auto f : tri.faces()) {
    const int i = face_row[f.idx()];
    int k = 0;
    std::array<int, 3> across{-1, -1, -1};
    for (auto h : f.halfedges()) {  // corner k = to(halfedge k): the order of f.vertices(), as the writers use
      out.corners[i][k] = row[h.to().idx()];
      const auto opposite = h.opp().face();
      across[k] = opposite.is_valid() ? face_row[opposite.idx()] : -1;
      ++k;
    }
    out.neighbors.push_back(across);
    const auto& c = out.corners[i];
    const AtlasVec3d n = OpenMesh::cross(out.positions[c[1]] - out.positions[c[0]], out.positions[c[2]] - out.positions[c[0]]);
    out.areas.push_back(0.5 * n.norm());
    out.normals.push_back(n.norm() > 0 ? n / n.norm() : AtlasVec3d(0, 0, 0));
  }
  return out;
}

struct AtlasChart {
  std::vector<int> faces;
  AtlasVec3d normal;  // projection direction: the seed's normal
};

// Region growing from the largest unassigned face: a face joins when its
// normal is within the cone of the seed's.
std::vector<AtlasChart> grow_charts(const AtlasFaces& faces, double cone_degrees) {
  const double min_dot = std::cos(cone_degrees * M_PI / 180.0);
  std::vector<int> order(faces.corners.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return faces.areas[a] > faces.areas[b]; });
  std::vector<int> chart_of(faces.corners.size(), -1);
  std::vector<AtlasChart> charts;
  for (int seed : order) {
    if (chart_of[seed] >= 0) continue;
    AtlasChart chart{{}, faces.normals[seed]};
    const bool degenerate = chart.normal.sqrnorm() == 0;  // alone in its chart
    std::queue<int> frontier;
    frontier.push(seed);
    chart_of[seed] = static_cast<int>(charts.size());
    while (!frontier.empty()) {
      const int f = frontier.front();
      frontier.pop();
      chart.faces.push_back(f);
      for (int g : faces.neighbors[f]) {
        if (degenerate || g < 0 || chart_of[g] >= 0 || OpenMesh::dot(faces.normals[g], chart.normal) < min_dot) continue;
        chart_of[g] = chart_of[seed];
        frontier.push(g);
      }
    }
    if (degenerate) chart.normal = AtlasVec3d(0, 0, 1);
    charts.push_back(std::move(chart));
  }
  return charts;
}

// A chart flattened: its corners in the chart's plane, rotated so the main
// axis is horizontal, translated to start at (0,0).
struct FlatChart {
  std::vector<std::array<texel::Point, 3>> corners;  // per chart face
  double width = 0, height = 0;
};

FlatChart flatten_chart(const AtlasFaces& faces, const AtlasChart& chart) {
  const AtlasVec3d n = chart.normal;
  const AtlasVec3d helper = std::fabs(n[0]) < 0.9 ? AtlasVec3d(1, 0, 0) : AtlasVec3d(0, 1, 0);
  const AtlasVec3d t = OpenMesh::cross(helper, n).normalized(), b = OpenMesh::cross(n, t);
  FlatChart flat;
  double sxx = 0, sxy = 0, syy = 0, mx = 0, my = 0;
  for (int f : chart.faces) {
    std::array<texel::Point, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const AtlasVec3d& p = faces.positions[faces.corners[f][k]];
      tri[k] = {OpenMesh::dot(p, t), OpenMesh::dot(p, b)};
      mx += tri[k][0], my += tri[k][1];
    }
    flat.corners.push_back(tri);
  }
  const double count = 3.0 * static_cast<double>(chart.faces.size());
  mx /= count, my /= count;
  for (const auto& tri : flat.corners) {
    for (const auto& p : tri) {
      sxx += (p[0] - mx) * (p[0] - mx), sxy += (p[0] - mx) * (p[1] - my), syy += (p[1] - my) * (p[1] - my);
    }
  }
  // Rotation (an isometry: no extra distortion) to the covariance's main axis.
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy), c = std::cos(angle), s = std::sin(angle);
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (auto& tri : flat.corners) {
    for (auto& p : tri) {
      p = {c * p[0] + s * p[1], -s * p[0] + c * p[1]};
      for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
  }
  for (auto& tri : flat.corners) {
    for (auto& p : tri) p = {p[0] - lo[0], p[1] - lo[1]};
  }
  flat.width = hi[0] - lo[0];
  flat.height = hi[1] - lo[1];
  return flat;
}

struct ChartPlacement {
  int x = 0, y = 0, width = 0, height = 0;  // the chart's rectangle in texels, padding included
};

int chart_footprint(double extent, double scale, int padding) {
  return static_cast<int>(std::floor(extent * scale)) + 1 + 2 * padding;
}

// Shelf packing, tallest first. Empty when the charts do not fit.
std::vector<ChartPlacement> pack_shelves(const std::vector<FlatChart>& flats, double scale, int size, int padding) {
  std::vector<ChartPlacement> out(flats.size());
  std::vector<int> order(flats.size());
  for (std::size_t i = 0; i < flats.size(); ++i) {
    out[i].width = chart_footprint(flats[i].width, scale, padding);
    out[i].height = chart_footprint(flats[i].height, scale, padding);
    if (out[i].width > size || out[i].height > size) return {};
  }
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return out[a].height > out[b].height; });
  int x = 0, y = 0, shelf = 0;
  for (int i : order) {
    if (x + out[i].width > size) x = 0, y += shelf, shelf = 0;
    if (y + out[i].height > size) return {};
    out[i].x = x, out[i].y = y;
    x += out[i].width;
    shelf = std::max(shelf, out[i].height);
  }
  return out;
}

// The largest scale (texels per unit) at which the shelves fit, by bisection.
std::vector<ChartPlacement> pack_at_largest_scale(const std::vector<FlatChart>& flats, int size, int padding, double& scale) {
  double largest = 0;
  for (const FlatChart& f : flats) largest = std::max({largest, f.width, f.height});
  double lo = 0, hi = largest > 0 ? size / largest : 1.0;
  std::vector<ChartPlacement> best = pack_shelves(flats, lo, size, padding);
  if (best.empty()) {
    const int side = 1 + 2 * padding;
    const int needed = 1 << static_cast<int>(std::ceil(std::log2(std::sqrt(static_cast<double>(flats.size())) * side)));
    throw InputError("a texture of " + std::to_string(size) + " texels cannot hold the atlas's " +
                     std::to_string(flats.size()) + " charts; use a size of at least " + std::to_string(needed));
  }
  for (int step = 0; step < 40; ++step) {
    const double mid = 0.5 * (lo + hi);
    auto placed = pack_shelves(flats, mid, size, padding);
    if (placed.empty()) {
      hi = mid;
    } else {
      lo = mid, best = std::move(placed);
    }
  }
  scale = lo;
  return best;
}

// Texel positions of a chart's corners at its placement.
std::vector<std::array<texel::Point, 3>> placed_corners(const FlatChart& flat, const ChartPlacement& at, double scale,
                                                        int padding, int size) {
  std::vector<std::array<texel::Point, 3>> out = flat.corners;
  for (auto& tri : out) {
    for (auto& p : tri) {
      // Rounded through the float uv that is stored, so checks see what the files hold.
      for (int k = 0; k < 2; ++k) {
        const double texel = (k == 0 ? at.x : at.y) + padding + p[k] * scale;
        p[k] = static_cast<double>(static_cast<float>(texel / size)) * size;
      }
    }
  }
  return out;
}

// Whether two faces of a placed chart cover one texel (a fold of the projection).
bool chart_folds(const std::vector<std::array<texel::Point, 3>>& corners, const ChartPlacement& at) {
  std::vector<char> covered(static_cast<std::size_t>(at.width) * at.height, 0);
  bool twice = false;
  for (const auto& tri : corners) {
    auto local = tri;
    for (auto& p : local) p = {p[0] - at.x, p[1] - at.y};  // exact: integers off doubles of floats
    texel::rasterize_triangle(local[0], local[1], local[2], at.width, at.height,
                              [&](int x, int y, double, double, double) {
                                char& c = covered[static_cast<std::size_t>(y) * at.width + x];
                                twice = twice || c;
                                c = 1;
                              });
    if (twice) return true;
  }
  return false;
}

// Splits a folded chart at the median of its main axis; each half's connected
// pieces become charts with the same projection (the cone bound still holds).
std::vector<AtlasChart> split_chart(const AtlasFaces& faces, const AtlasChart& chart, const FlatChart& flat) {
  std::vector<std::pair<double, int>> along;
  for (std::size_t i = 0; i < chart.faces.size(); ++i) {
    const auto& t = flat.corners[i];
    along.push_back({t[0][0] + t[1][0] + t[2][0], chart.faces[i]});
  }
  std::sort(along.begin(), along.end());
  std::vector<int> side(faces.corners.size(), -1);
  for (std::size_t i = 0; i < along.size(); ++i) side[along[i].second] = i < along.size() / 2 ? 0 : 1;
  std::vector<AtlasChart> out;
  for (int seed : chart.faces) {
    if (side[seed] < 0) continue;
    AtlasChart piece{{}, chart.normal};
    const int s = side[seed];
    side[seed] = -1;
    std::vector<int> stack{seed};
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      piece.faces.push_back(f);
      for (int g : faces.neighbors[f]) {
        if (g >= 0 && side[g] == s) side[g] = -1, stack.push_back(g);
      }
    }
    out.push_back(std::move(piece));
  }
  return out;
}

double atlas_max_area_stretch(const AtlasFaces& faces, const UvAtlas& atlas) {
  double area_3d = 0, area_uv = 0;
  std::vector<double> uv_areas(faces.corners.size());
  for (std::size_t f = 0; f < faces.corners.size(); ++f) {
    const auto* uv = &atlas.corner_uv[3 * f];
    uv_areas[f] = 0.5 * std::fabs((uv[1][0] - uv[0][0]) * (uv[2][1] - uv[0][1]) -
                                  (uv[1][1] - uv[0][1]) * (uv[2][0] - uv[0][0]));
    area_3d += faces.areas[f], area_uv += uv_areas[f];
  }
  double worst = 1.0;
  for (std::size_t f = 0; f < faces.corners.size(); ++f) {
    if (faces.areas[f] > 1e-12 * area_3d && uv_areas[f] > 0)
      worst = std::max(worst, (faces.areas[f] / area_3d) / (uv_areas[f] / area_uv));
  }
  return worst;
}

}  // namespace

bool is_valid_texture_size(std::int64_t size) { return size >= 16 && size <= 8192 && (size & (size - 1)) == 0; }

UvAtlas build_uv_atlas(const Mesh& mesh, const AtlasOptions& options) {
  if (!is_valid_texture_size(options.size))
    throw ConfigError("texture size " + std::to_string(options.size) +
                      " is not a power of two from 16 to 8192 (e.g. 1024)");
  if (!(options.cone_degrees > 0 && options.cone_degrees < 90) || options.padding < 1)
    throw ConfigError("atlas: cone_degrees must be in (0, 90) and padding >= 1");
  const AtlasFaces faces = collect_atlas_faces(mesh);
  if (faces.corners.empty()) throw InputError("cannot bake a texture for a mesh without faces");
  std::vector<AtlasChart> charts = grow_charts(faces, options.cone_degrees);
  UvAtlas atlas;
  atlas.size = options.size;
  for (;;) {  // ends: a split_chart chart has fewer faces, and one face never folds
    std::vector<FlatChart> flats;
    for (const AtlasChart& c : charts) flats.push_back(flatten_chart(faces, c));
    double scale = 0;
    const std::vector<ChartPlacement> placed = pack_at_largest_scale(flats, options.size, options.padding, scale);
    std::vector<AtlasChart> next;
    atlas.chart_of_face.assign(faces.corners.size(), -1);
    atlas.corner_uv.assign(3 * faces.corners.size(), {0.f, 0.f});
    for (std::size_t i = 0; i < charts.size(); ++i) {
      const auto corners = placed_corners(flats[i], placed[i], scale, options.padding, options.size);
      if (charts[i].faces.size() > 1 && chart_folds(corners, placed[i])) {
        for (AtlasChart& piece : split_chart(faces, charts[i], flats[i])) next.push_back(std::move(piece));
        continue;
      }
      for (std::size_t j = 0; j < charts[i].faces.size(); ++j) {
        const int f = charts[i].faces[j];
        atlas.chart_of_face[f] = static_cast<int>(i);
        for (int k = 0; k < 3; ++k) {
          atlas.corner_uv[3 * f + k] = {static_cast<float>(corners[j][k][0] / options.size),
                                        static_cast<float>(corners[j][k][1] / options.size)};
        }
      }
      next.push_back(charts[i]);
    }
    if (next.size() == charts.size()) break;
    charts = std::move(next);
  }
  atlas.charts = static_cast<int>(charts.size());
  atlas.max_area_stretch = atlas_max_area_stretch(faces, atlas);
  return atlas;
}

}  // namespace r3m
