// Property tests: full passes over the shared meshes and generated primitives
// keep the invariants the optimization relies on.
#include <ATen/ATen.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <tuple>

#include "r3m/mesh/io.h"
#include "r3m/mesh/mesh_tensors.h"
#include "r3m/mesh/primitives.h"
#include "r3m/mesh/stats.h"
#include "r3m/remesh/quality.h"
#include "r3m/remesh/remesh.h"
#include "remesh_test_util.h"

namespace r3m {
namespace {

Mesh make_named(const std::string& name) {
  if (name == "cube") return make_cube();
  if (name == "icosphere") return make_icosphere(3);
  if (name == "cylinder") return make_cylinder(24, 6);
  if (name == "grid") return test::make_grid(12, true);
  return load_mesh(std::filesystem::path(R3M_SHARED_DATA) / "meshes" / (name + ".obj")).mesh;
}

// M^S: the static mesh for the shared meshes; a styled cap for the sphere, so
// that a pass on it does all three operations.
at::Tensor stylized_for(const std::string& name, const Mesh& mesh) {
  if (name == "icosphere") return test::bumpy_positions(mesh, 0.05f, 0.25f);
  return test::positions_of(mesh);
}

using FaceKey = std::array<VertexId, 3>;

// A face by its corner ids, rotated so the smallest comes first (orientation kept).
FaceKey face_key(const Mesh& mesh, TriMesh::FaceHandle f) {
  FaceKey k{};
  int i = 0;
  for (auto v : mesh.tri().fv_range(f)) k[i++] = mesh.id(v);
  while (k[0] > k[1] || k[0] > k[2]) std::rotate(k.begin(), k.begin() + 1, k.end());
  return k;
}

std::set<FaceKey> face_keys(const Mesh& mesh) {
  std::set<FaceKey> out;
  for (auto f : mesh.tri().faces()) out.insert(face_key(mesh, f));
  return out;
}

class RemeshProperties : public ::testing::TestWithParam<std::tuple<std::string, bool>> {};

// The checks of one pass, against the mesh as it was before it.
void expect_pass_invariants(const Mesh& before, const Mesh& after, const RemeshReport& report, bool collapse) {
  const MeshStats sb = compute_stats(before), sa = compute_stats(after);
  EXPECT_EQ(sa.boundary_loops, sb.boundary_loops) << "closed stays closed, boundaries stay boundaries";
  EXPECT_EQ(sa.euler, sb.euler);
  EXPECT_EQ(sa.components, sb.components);
  EXPECT_TRUE(sa.manifold);
  const double scale = std::max({sb.bbox.max[0] - sb.bbox.min[0], sb.bbox.max[1] - sb.bbox.min[1],
                                 sb.bbox.max[2] - sb.bbox.min[2]});
  // No zero-area face appears (the input's own smallest face is the floor).
  const double floor = std::min(test::min_face_area(before), 1e-12 * scale * scale);
  EXPECT_GE(test::min_face_area(after), floor) << "zero-area face";
  EXPECT_GT(test::min_face_area(after), 0.0) << "zero-area face";
  // Ids: unique; survivors unmoved; exactly the split ids are new.
  const auto pb = test::points_by_id(before), pa = test::points_by_id(after);
  EXPECT_EQ(pa.size(), after.n_vertices()) << "duplicate ids";
  std::set<VertexId> removed, added;
  for (const auto& c : report.collapses) removed.insert(c.removed);
  for (const auto& s : report.splits) added.insert(s.id);
  for (const auto& [id, p] : pb) {
    if (removed.count(id)) {
      EXPECT_EQ(pa.count(id), 0u);
    } else {
      ASSERT_EQ(pa.count(id), 1u) << "untouched vertex " << id << " vanished";
      EXPECT_EQ(pa.at(id), p) << "untouched vertex " << id << " moved";
    }
  }
  for (const auto& [id, p] : pa) EXPECT_TRUE(pb.count(id) || added.count(id)) << "unexpected id " << id;
  // Boundary vertices stay on the boundary and interior ones inside.
  std::map<VertexId, bool> was_boundary;
  for (auto v : before.tri().vertices()) was_boundary[before.id(v)] = before.tri().is_boundary(v);
  for (auto v : after.tri().vertices()) {
    const auto it = was_boundary.find(after.id(v));
    if (it != was_boundary.end()) {
      EXPECT_EQ(after.tri().is_boundary(v), it->second) << "vertex " << after.id(v);
    }
  }
  EXPECT_EQ(after.n_vertices(), before.n_vertices() + report.splits.size() - report.collapses.size());
  // A new face must agree with at least one pre-pass face around its
  // surviving corners (the input itself may hold folds, so "all" would fail
  // on the input already).
  const auto around = test::face_normals_around_by_id(before);
  const std::set<FaceKey> old_faces = face_keys(before);
  std::map<VertexId, std::array<VertexId, 2>> parents_of;
  for (const auto& split : report.splits) parents_of[split.id] = split.parents;
  for (auto f : after.tri().faces()) {
    if (old_faces.count(face_key(after, f))) continue;
    const Vec3 n = after.tri().calc_face_normal(f);
    double best = -1.0;
    for (auto v : after.tri().fv_range(f)) {
      // A split vertex stands for its parents (a face may have three new corners).
      const auto parents = parents_of.find(after.id(v));
      const std::vector<VertexId> sources =
          parents == parents_of.end() ? std::vector<VertexId>{after.id(v)}
                                      : std::vector<VertexId>{parents->second[0], parents->second[1]};
      for (VertexId id : sources) {
        const auto it = around.find(id);
        if (it == around.end()) continue;
        for (const auto& m : it->second) best = std::max(best, n[0] * m[0] + n[1] * m[1] + n[2] * m[2]);
      }
    }
    EXPECT_GT(best, 0.0) << "face flipped against its pre-pass neighbourhood";
  }
  if (!collapse) {
    const double area_before = surface_area(before.tri()), area_after = surface_area(after.tri());
    EXPECT_NEAR(area_after, area_before, 0.01 * area_before);
  }
}

TEST_P(RemeshProperties, PassesKeepTheInvariants) {
  const auto& [name, collapse] = GetParam();
  Mesh mesh = make_named(name);
  RemeshOptions options;
  options.collapse = collapse;
  std::size_t operations = 0;
  // Two passes on the 15-25k-vertex meshes keep the suite quick (and under ASan).
  const int passes = mesh.n_vertices() > 10000 ? 2 : 3;
  for (int pass = 0; pass < passes; ++pass) {
    SCOPED_TRACE("pass " + std::to_string(pass));
    const Mesh before = mesh;
    RemeshOptions flip_only = options;
    flip_only.split = flip_only.collapse = false;
    const RemeshReport report = remesh(mesh, pass == 0 ? stylized_for(name, mesh) : test::positions_of(mesh), options);
    operations += report.splits.size() + report.collapses.size() + report.flips.size();
    expect_pass_invariants(before, mesh, report, collapse);
    if (HasFatalFailure() || HasFailure()) return;
    // A flip-only pass never raises Phi.
    const Mesh before_flip = mesh;
    const long phi = valence_energy(mesh.tri());
    const double angle = min_angle_degrees(mesh.tri());
    const RemeshReport flips = remesh(mesh, test::positions_of(mesh), flip_only);
    // Flips make no sliver: the smallest angle stays above the guard or where it was.
    EXPECT_GE(min_angle_degrees(mesh.tri()), std::min(angle, double{options.min_angle_degrees}) - 1e-6);
    EXPECT_LE(valence_energy(mesh.tri()), phi);
    if (!flips.flips.empty()) {
      EXPECT_LT(valence_energy(mesh.tri()), phi);
    }
    expect_pass_invariants(before_flip, mesh, flips, false);
  }
  if (name != "cube") {
    EXPECT_GT(operations, 0u) << "the pass did nothing on " << name;
  }
}

std::string param_name(const ::testing::TestParamInfo<std::tuple<std::string, bool>>& info) {
  return std::get<0>(info.param) + (std::get<1>(info.param) ? "_all" : "_split_flip");
}

INSTANTIATE_TEST_SUITE_P(Meshes, RemeshProperties,
                         ::testing::Combine(::testing::Values("cube", "icosphere", "cylinder", "grid", "suzanne",
                                                              "woody", "teapot", "candle", "vase", "lamp", "horse",
                                                              "person"),
                                            ::testing::Bool()),
                         param_name);

}  // namespace
}  // namespace r3m
