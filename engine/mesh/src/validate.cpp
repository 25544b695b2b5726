#include "r3m/mesh/validate.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_set>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

using Tri = std::array<std::int64_t, 3>;

// ---------------------------------------------------------------------------
// Fatal checks
// ---------------------------------------------------------------------------

void check_soup(const MeshSoup& soup, const std::string& source) {
  if (soup.positions.empty()) {
    throw EmptyMeshError("'" + source + "' contains no vertices: the file is empty or not a mesh");
  }
  for (std::size_t i = 0; i < soup.positions.size(); ++i) {
    const Vec3& p = soup.positions[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      throw NonFiniteError("'" + source + "': vertex " + std::to_string(i) + " (0-based) has a non-finite coordinate (" +
                           std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) +
                           "); fix or remove it");
    }
  }
  if (soup.polygon_sizes.empty()) {
    throw EmptyMeshError("'" + source + "' has " + std::to_string(soup.positions.size()) +
                         " vertices but no faces (a point cloud?); a triangle mesh is needed");
  }
}

// ---------------------------------------------------------------------------
// Face list clean-up
// ---------------------------------------------------------------------------

std::vector<Tri> triangulate(const MeshSoup& soup, const std::string& source, ValidationReport& report) {
  const auto n = static_cast<std::int64_t>(soup.positions.size());
  std::vector<Tri> tris;
  tris.reserve(soup.polygon_sizes.size());
  std::size_t offset = 0;
  for (std::size_t f = 0; f < soup.polygon_sizes.size(); ++f) {
    const std::size_t size = soup.polygon_sizes[f];
    if (offset + size > soup.indices.size()) {
      throw ParseError("'" + source + "': face " + std::to_string(f) + " is cut short (truncated file?)");
    }
    const std::int64_t* corners = soup.indices.data() + offset;
    for (std::size_t k = 0; k < size; ++k) {
      if (corners[k] < 0 || corners[k] >= n) {
        throw IndexRangeError("'" + source + "': face " + std::to_string(f) + " references vertex " +
                              std::to_string(corners[k]) + " (0-based) but the file has only " + std::to_string(n) +
                              " vertices (truncated or corrupt file?)");
      }
    }
    offset += size;
    if (size < 3) {
      ++report.degenerate_faces;
      continue;
    }
    if (size > 3) ++report.polygons_triangulated;
    for (std::size_t k = 1; k + 1 < size; ++k) tris.push_back({corners[0], corners[k], corners[k + 1]});
  }
  return tris;
}

double bbox_diagonal(const std::vector<Vec3>& positions) {
  Vec3 lo = positions.front(), hi = positions.front();
  for (const Vec3& p : positions) {
    lo.minimize(p);
    hi.maximize(p);
  }
  return static_cast<double>((hi - lo).norm());
}

bool is_degenerate(const Tri& t, const std::vector<Vec3>& positions, double min_double_area) {
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const OpenMesh::Vec3d a(positions[t[0]]), b(positions[t[1]]), c(positions[t[2]]);
  return OpenMesh::cross(b - a, c - a).norm() <= min_double_area;
}

struct TriKeyHash {
  std::size_t operator()(const Tri& t) const {
    return std::hash<std::int64_t>()(t[0] * 73856093 ^ t[1] * 19349663 ^ t[2] * 83492791);
  }
};

// Drops faces with a repeated corner or (numerically) zero area, then faces
// with the same corner set as an earlier one.
std::vector<Tri> drop_bad_faces(const std::vector<Tri>& tris, const std::vector<Vec3>& positions,
                                ValidationReport& report) {
  const double diagonal = bbox_diagonal(positions);
  const double min_double_area = 1e-12 * diagonal * diagonal;
  std::unordered_set<Tri, TriKeyHash> seen;
  seen.reserve(tris.size());
  std::vector<Tri> kept;
  kept.reserve(tris.size());
  for (const Tri& t : tris) {
    if (is_degenerate(t, positions, min_double_area)) {
      ++report.degenerate_faces;
      continue;
    }
    Tri key = t;
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) {
      ++report.duplicate_faces;
      continue;
    }
    kept.push_back(t);
  }
  return kept;
}

// ---------------------------------------------------------------------------
// Edge adjacency: each face edge k runs from corner k to corner k+1
// ---------------------------------------------------------------------------

constexpr std::int64_t kNone = -1;

std::uint64_t edge_key(std::int64_t a, std::int64_t b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return lo << 32 | hi;
}

struct Adjacency {
  std::vector<std::int64_t> neighbour;  // [3 * faces]: face across edge k, or kNone
  std::vector<char> same_direction;     // [3 * faces]: both faces run the edge the same way
};

// Faces beyond the second on an edge are marked for detaching; the others are
// linked across their shared edges.
Adjacency build_adjacency(const std::vector<Tri>& tris, std::vector<char>& detached, ValidationReport& report) {
  struct Half {
    std::uint64_t key;
    std::int64_t face;
    int corner;
  };
  std::vector<Half> halves;
  halves.reserve(tris.size() * 3);
  for (std::size_t f = 0; f < tris.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      halves.push_back({edge_key(tris[f][k], tris[f][(k + 1) % 3]), static_cast<std::int64_t>(f), k});
    }
  }
  std::sort(halves.begin(), halves.end(), [](const Half& x, const Half& y) {
    return x.key != y.key ? x.key < y.key : x.face < y.face;
  });
  Adjacency adj{std::vector<std::int64_t>(tris.size() * 3, kNone), std::vector<char>(tris.size() * 3, 0)};
  for (std::size_t begin = 0; begin < halves.size();) {
    std::size_t end = begin;
    while (end < halves.size() && halves[end].key == halves[begin].key) ++end;
    if (end - begin > 2) {
      ++report.nonmanifold_edges;
      for (std::size_t i = begin + 2; i < end; ++i) detached[halves[i].face] = 1;
    }
    begin = end;
  }
  for (std::size_t begin = 0; begin < halves.size();) {
    std::size_t end = begin;
    std::vector<const Half*> live;
    for (; end < halves.size() && halves[end].key == halves[begin].key; ++end) {
      if (!detached[halves[end].face]) live.push_back(&halves[end]);
    }
    if (live.size() == 2) {
      const Half& x = *live[0];
      const Half& y = *live[1];
      const bool same = tris[x.face][x.corner] == tris[y.face][y.corner];
      adj.neighbour[3 * x.face + x.corner] = y.face;
      adj.neighbour[3 * y.face + y.corner] = x.face;
      adj.same_direction[3 * x.face + x.corner] = same;
      adj.same_direction[3 * y.face + y.corner] = same;
    }
    begin = end;
  }
  return adj;
}

// ---------------------------------------------------------------------------
// Orientation: flood fill per component, keeping the majority orientation
// ---------------------------------------------------------------------------

std::vector<char> orient_consistently(const std::vector<Tri>& tris, const Adjacency& adj,
                                      std::vector<char>& detached, ValidationReport& report) {
  std::vector<char> flip(tris.size(), 0), visited(tris.size(), 0);
  std::vector<std::int64_t> component, stack;
  bool conflict = false;
  for (std::size_t seed = 0; seed < tris.size(); ++seed) {
    if (visited[seed] || detached[seed]) continue;
    component.clear();
    stack.assign(1, static_cast<std::int64_t>(seed));
    visited[seed] = 1;
    while (!stack.empty()) {
      const std::int64_t f = stack.back();
      stack.pop_back();
      component.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const std::int64_t g = adj.neighbour[3 * f + k];
        if (g == kNone || detached[g]) continue;
        const char wanted = flip[f] ^ adj.same_direction[3 * f + k];
        if (!visited[g]) {
          visited[g] = 1;
          flip[g] = wanted;
          stack.push_back(g);
        } else if (flip[g] != wanted) {
          detached[g] = 1;  // non-orientable: cut the face out
          conflict = true;
        }
      }
    }
    const auto flipped = std::count_if(component.begin(), component.end(), [&](std::int64_t f) { return flip[f]; });
    const bool invert = 2 * static_cast<std::size_t>(flipped) > component.size();
    if (invert) {
      for (std::int64_t f : component) flip[f] ^= 1;
    }
    report.reoriented_faces += invert ? component.size() - flipped : flipped;
  }
  if (conflict) report.warnings.push_back("a non-orientable patch was found; faces were detached to cut it open");
  return flip;
}

// ---------------------------------------------------------------------------
// Bowtie vertices: one vertex copy per fan of faces
// ---------------------------------------------------------------------------

struct FaceCorner {
  std::int64_t face;
  int corner;
};

std::vector<std::vector<FaceCorner>> incident_corners(const std::vector<Tri>& tris, const std::vector<char>& detached,
                                                      std::size_t n_vertices) {
  std::vector<std::vector<FaceCorner>> incident(n_vertices);
  for (std::size_t f = 0; f < tris.size(); ++f) {
    if (detached[f]) continue;
    for (int k = 0; k < 3; ++k) incident[tris[f][k]].push_back({static_cast<std::int64_t>(f), k});
  }
  return incident;
}

std::int64_t find_root(std::vector<std::int64_t>& parent, std::int64_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Groups the faces around one vertex into fans connected across edges that
// contain the vertex; returns the fan index of every incident corner.
std::vector<std::int64_t> fans_around(const std::vector<FaceCorner>& around, const Adjacency& adj) {
  std::vector<std::int64_t> parent(around.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t i = 0; i < around.size(); ++i) {
    const auto [f, k] = around[i];
    // The two edges of f that contain the vertex: k (k -> k+1) and k-1 (k-1 -> k).
    for (int edge : {k, (k + 2) % 3}) {
      const std::int64_t g = adj.neighbour[3 * f + edge];
      if (g == kNone) continue;
      for (std::size_t j = 0; j < around.size(); ++j) {
        if (around[j].face == g) parent[find_root(parent, i)] = find_root(parent, j);
      }
    }
  }
  for (std::size_t i = 0; i < around.size(); ++i) parent[i] = find_root(parent, i);
  return parent;
}

void split_bowties(std::vector<Tri>& tris, const std::vector<char>& detached, const Adjacency& adj,
                   std::vector<Vec3>& positions, std::vector<Vec3>& colors, ValidationReport& report) {
  const auto incident = incident_corners(tris, detached, positions.size());
  for (std::size_t v = 0; v < incident.size(); ++v) {
    const auto& around = incident[v];
    if (around.size() < 2) continue;
    const auto fan = fans_around(around, adj);
    const std::int64_t first_fan = fan[0];
    std::vector<std::pair<std::int64_t, std::int64_t>> copy_of_fan;  // fan root -> new vertex
    for (std::size_t i = 0; i < around.size(); ++i) {
      if (fan[i] == first_fan) continue;
      auto it = std::find_if(copy_of_fan.begin(), copy_of_fan.end(), [&](auto& p) { return p.first == fan[i]; });
      if (it == copy_of_fan.end()) {
        positions.push_back(positions[v]);
        if (!colors.empty()) colors.push_back(colors[v]);
        copy_of_fan.emplace_back(fan[i], static_cast<std::int64_t>(positions.size() - 1));
        it = copy_of_fan.end() - 1;
      }
      tris[around[i].face][around[i].corner] = it->second;
    }
    if (!copy_of_fan.empty()) ++report.nonmanifold_vertices;
  }
}

// ---------------------------------------------------------------------------
// Assembly
// ---------------------------------------------------------------------------

void add_warnings(ValidationReport& r) {
  auto note = [&r](std::size_t count, const std::string& what) {
    if (count > 0) r.warnings.push_back(std::to_string(count) + " " + what);
  };
  note(r.polygons_triangulated, "polygons with more than 3 corners were triangulated");
  note(r.degenerate_faces, "degenerate faces (repeated corner or zero area) were dropped");
  note(r.duplicate_faces, "duplicate faces were dropped");
  note(r.unreferenced_vertices, "unreferenced vertices were dropped");
  note(r.nonmanifold_edges, "non-manifold edges (more than two faces) were repaired by detaching the extra faces");
  note(r.nonmanifold_vertices, "non-manifold vertices were split, one copy per fan of faces");
  note(r.reoriented_faces, "faces were flipped to agree with the orientation of their neighbours");
  note(r.detached_faces, "faces were detached onto their own vertices");
}

std::size_t count_unreferenced(const std::vector<Tri>& tris, std::size_t n_vertices) {
  std::vector<char> used(n_vertices, 0);
  for (const Tri& t : tris) used[t[0]] = used[t[1]] = used[t[2]] = 1;
  return static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
}

class MeshAssembler {
 public:
  // Referenced vertices are created up front in file order, so ids follow it.
  MeshAssembler(const std::vector<Vec3>& positions, const std::vector<Vec3>& colors, const std::vector<Tri>& tris,
                const std::vector<char>& detached)
      : positions_(positions), colors_(colors), handle_of_(positions.size()) {
    std::vector<char> used(positions.size(), 0);
    for (std::size_t f = 0; f < tris.size(); ++f) {
      if (!detached[f]) used[tris[f][0]] = used[tris[f][1]] = used[tris[f][2]] = 1;
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (used[i]) handle_of_[i] = copy(static_cast<std::int64_t>(i));
    }
  }

  // Adds a face on shared vertices; if OpenMesh refuses it (a topology
  // problem the repairs above did not catch), on fresh copies instead.
  void add(const Tri& t, bool detach, ValidationReport& report) {
    if (!detach) {
      if (mesh_.tri().add_face(vertex(t[0]), vertex(t[1]), vertex(t[2])).is_valid()) return;
    }
    ++report.detached_faces;
    refused_ = refused_ || !detach;
    mesh_.tri().add_face(copy(t[0]), copy(t[1]), copy(t[2]));
  }

  Mesh take() {
    if (refused_) {  // a refused face may leave its shared corners unused
      mesh_.tri().delete_isolated_vertices();
      mesh_.garbage_collection();
    }
    mesh_.set_has_colors(!colors_.empty());
    return std::move(mesh_);
  }

 private:
  TriMesh::VertexHandle vertex(std::int64_t i) const { return handle_of_[i]; }
  TriMesh::VertexHandle copy(std::int64_t i) {
    const auto v = mesh_.add_vertex(positions_[i]);
    if (!colors_.empty()) mesh_.tri().set_color(v, colors_[i]);
    return v;
  }

  const std::vector<Vec3>& positions_;
  const std::vector<Vec3>& colors_;
  std::vector<TriMesh::VertexHandle> handle_of_;
  Mesh mesh_;
  bool refused_ = false;
};

}  // namespace

BuiltMesh build_mesh(const MeshSoup& soup, const std::string& source) {
  check_soup(soup, source);
  BuiltMesh out;
  ValidationReport& report = out.report;
  report.warnings = soup.warnings;
  std::vector<Tri> tris = drop_bad_faces(triangulate(soup, source, report), soup.positions, report);
  if (tris.empty()) {
    throw EmptyMeshError("'" + source + "' has no usable faces: all " + std::to_string(soup.polygon_sizes.size()) +
                         " faces are degenerate or duplicates");
  }
  report.unreferenced_vertices = count_unreferenced(tris, soup.positions.size());

  std::vector<char> detached(tris.size(), 0);
  const Adjacency adj = build_adjacency(tris, detached, report);
  const std::vector<char> flip = orient_consistently(tris, adj, detached, report);
  for (std::size_t f = 0; f < tris.size(); ++f) {
    if (flip[f]) std::swap(tris[f][1], tris[f][2]);
  }
  // Flipping reverses corner order, which the adjacency's edge numbering
  // assumed; rebuild it on the oriented faces before splitting bowties.
  std::vector<char> no_new_detach = detached;
  ValidationReport scratch;
  const Adjacency oriented = build_adjacency(tris, no_new_detach, scratch);

  std::vector<Vec3> positions = soup.positions;
  std::vector<Vec3> colors = soup.colors.size() == soup.positions.size() ? soup.colors : std::vector<Vec3>{};
  split_bowties(tris, detached, oriented, positions, colors, report);

  MeshAssembler assembler(positions, colors, tris, detached);
  for (std::size_t f = 0; f < tris.size(); ++f) assembler.add(tris[f], detached[f], report);
  out.mesh = assembler.take();
  add_warnings(report);
  return out;
}

}  // namespace r3m
