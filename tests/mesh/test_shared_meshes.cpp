// Loads every mesh in the fixtures (tests/data/shared/meshes) and checks counts and invariants
// against values this test computes itself from the raw OBJ text.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "r3m/mesh/io.h"
#include "r3m/mesh/stats.h"

namespace r3m {
namespace {

namespace fs = std::filesystem;

// Counts computed from the OBJ text alone, with no engine code.
struct ObjFacts {
  std::size_t polygons_over_3 = 0, duplicates = 0, referenced = 0;
  std::size_t triangles = 0, edges = 0, boundary_edges = 0, nonmanifold_edges = 0;
  std::size_t components = 0, boundary_loops = 0;
};

struct ObjText {
  std::vector<std::array<double, 3>> v;
  std::vector<std::vector<long>> polygons;
};

ObjText parse_obj(const fs::path& path) {
  ObjText obj;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    ss >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      ss >> p[0] >> p[1] >> p[2];
      obj.v.push_back(p);
    } else if (tag == "f") {
      std::vector<long> poly;
      for (std::string corner; ss >> corner;) {
        const long i = std::stol(corner.substr(0, corner.find('/')));
        poly.push_back(i > 0 ? i - 1 : static_cast<long>(obj.v.size()) + i);
      }
      obj.polygons.push_back(poly);
    }
  }
  return obj;
}

long find(std::vector<long>& parent, long i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

std::size_t count_sets(std::vector<long>& parent, const std::vector<char>& member) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < parent.size(); ++i) n += member[i] && find(parent, static_cast<long>(i)) == static_cast<long>(i);
  return n;
}

ObjFacts facts_of(const ObjText& obj) {
  ObjFacts facts;
  std::set<std::array<long, 3>> seen;
  std::vector<std::array<long, 3>> tris;
  for (const auto& poly : obj.polygons) {
    facts.polygons_over_3 += poly.size() > 3;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      std::array<long, 3> t{poly[0], poly[k], poly[k + 1]};
      std::array<long, 3> key = t;
      std::sort(key.begin(), key.end());
      if (!seen.insert(key).second) {
        ++facts.duplicates;
        continue;
      }
      tris.push_back(t);
    }
  }
  facts.triangles = tris.size();
  std::map<std::pair<long, long>, int> faces_on_edge;
  std::vector<char> used(obj.v.size(), 0);
  std::vector<long> parent(obj.v.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) {
      used[t[k]] = 1;
      ++faces_on_edge[std::minmax(t[k], t[(k + 1) % 3])];
      parent[find(parent, t[k])] = find(parent, t[(k + 1) % 3]);
    }
  }
  facts.referenced = static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
  facts.components = count_sets(parent, used);
  std::vector<long> loop_parent(obj.v.size());
  std::iota(loop_parent.begin(), loop_parent.end(), 0);
  std::vector<char> on_boundary(obj.v.size(), 0);
  for (const auto& [edge, count] : faces_on_edge) {
    facts.nonmanifold_edges += count > 2;
    if (count != 1) continue;
    ++facts.boundary_edges;
    on_boundary[edge.first] = on_boundary[edge.second] = 1;
    loop_parent[find(loop_parent, edge.first)] = find(loop_parent, edge.second);
  }
  facts.edges = faces_on_edge.size();
  facts.boundary_loops = count_sets(loop_parent, on_boundary);
  return facts;
}

// Sum of angle defects; equals 2 pi chi on a closed surface (Gauss-Bonnet).
double total_angle_defect(const TriMesh& tri) {
  double defect = 0;
  for (auto v : tri.vertices()) {
    double angles = 0;
    for (auto h : tri.voh_range(v)) {
      if (tri.is_boundary(h)) continue;
      const OpenMesh::Vec3d p(tri.point(v));
      const OpenMesh::Vec3d a = OpenMesh::Vec3d(tri.point(tri.to_vertex_handle(h))) - p;
      const OpenMesh::Vec3d b = OpenMesh::Vec3d(tri.point(tri.to_vertex_handle(tri.next_halfedge_handle(h)))) - p;
      angles += std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b));
    }
    defect += 2 * M_PI - angles;
  }
  return defect;
}

class SharedMesh : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedMesh, CountsAndInvariantsMatchIndependentParse) {
  const fs::path path = fs::path(R3M_SHARED_DATA) / "meshes" / GetParam();
  const ObjFacts expect = facts_of(parse_obj(path));
  const BuiltMesh built = load_mesh(path);
  const MeshStats s = compute_stats(built.mesh);
  const ValidationReport& r = built.report;

  EXPECT_EQ(r.polygons_triangulated, expect.polygons_over_3);
  EXPECT_EQ(r.duplicate_faces, expect.duplicates);
  EXPECT_EQ(r.nonmanifold_edges, expect.nonmanifold_edges);
  EXPECT_EQ(r.degenerate_faces, 0u) << "the shared meshes have no degenerate faces";
  EXPECT_EQ(s.faces, expect.triangles);
  EXPECT_EQ(s.euler, static_cast<long>(s.vertices) - static_cast<long>(s.edges) + static_cast<long>(s.faces));
  EXPECT_TRUE(s.manifold) << "after repair every vertex has one fan";

  if (r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0) {
    EXPECT_EQ(s.vertices, expect.referenced);
    EXPECT_EQ(s.edges, expect.edges);
    EXPECT_EQ(s.components, expect.components);
    EXPECT_EQ(s.boundary_loops, expect.boundary_loops);
  } else {
    // Splitting bowties adds vertices but keeps faces and edges.
    EXPECT_GE(s.vertices, expect.referenced);
  }
  EXPECT_EQ(s.boundary_loops == 0, expect.boundary_edges == 0);
  if (s.boundary_loops == 0) {
    EXPECT_NEAR(total_angle_defect(built.mesh.tri()), 2 * M_PI * static_cast<double>(s.euler), 1e-2);
  }
  EXPECT_GT(s.edge_length.min, 0.0);
  EXPECT_LE(s.edge_length.min, s.edge_length.median);
  EXPECT_LE(s.edge_length.median, s.edge_length.max);
  EXPECT_LE(s.edge_length.max, std::sqrt(3.0) + 1e-6) << "edges of a unit box are at most its diagonal";
}

std::vector<std::string> shared_mesh_names() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(R3M_SHARED_DATA) / "meshes")) {
    if (entry.path().extension() == ".obj") names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(AllSharedMeshes, SharedMesh, ::testing::ValuesIn(shared_mesh_names()),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

TEST(SharedMeshes, KnownClosedGenusZeroMeshes) {
  for (const char* name : {"candle.obj", "horse.obj", "lamp.obj", "vase.obj"}) {
    const MeshStats s = compute_stats(load_mesh(fs::path(R3M_SHARED_DATA) / "meshes" / name).mesh);
    EXPECT_EQ(s.boundary_loops, 0u) << name;
    EXPECT_EQ(s.euler, 2) << name;
    EXPECT_EQ(s.genus, 0) << name;
  }
}

}  // namespace
}  // namespace r3m
