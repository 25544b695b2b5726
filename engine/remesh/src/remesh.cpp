#include "r3m/remesh/remesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "detail.h"
#include "r3m/core/angles.h"
#include "r3m/core/errors.h"
#include "r3m/mesh/normalize.h"
#include "r3m/remesh/quality.h"

namespace r3m {

namespace {

using VH = TriMesh::VertexHandle;
using EH = TriMesh::EdgeHandle;
using HH = TriMesh::HalfedgeHandle;
using FH = TriMesh::FaceHandle;
using Vec3d = OpenMesh::Vec3d;

using remesh_detail::to_d;

// Twice the area, along the face normal, of the counter-clockwise triangle (a, b, c).
Vec3d area_normal(const Vec3d& a, const Vec3d& b, const Vec3d& c) { return OpenMesh::cross(b - a, c - a); }

// Whether `after` is a non-degenerate triangle normal within the angle whose
// cosine is `min_cos` of `before` (both unnormalized area normals).
bool normal_kept(const Vec3d& before, const Vec3d& after, double min_area2, double min_cos) {
  const double len_after = after.norm(), len_before = before.norm();
  if (len_after <= min_area2 || len_before <= 0.0) return false;
  return OpenMesh::dot(before, after) > min_cos * len_before * len_after;
}

// Smallest corner angle of triangle (a, b, c), in radians.
double min_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d p[3] = {a, b, c};
  double smallest = M_PI;
  for (int i = 0; i < 3; ++i) {
    const Vec3d u = p[(i + 1) % 3] - p[i], w = p[(i + 2) % 3] - p[i];
    const double denom = u.norm() * w.norm();
    if (denom <= 0.0) return 0.0;
    smallest = std::min(smallest, std::acos(std::clamp(OpenMesh::dot(u, w) / denom, -1.0, 1.0)));
  }
  return smallest;
}

// The pass's state: per-vertex decisions from M^S indexed by base handle, the
// thresholds in base-mesh units, and the three operations. Vertices added by
// splits are appended (NaN ratio: never selected again within the pass).
class Remesher {
 public:
  // kPaper: decisions from the density field.
  Remesher(Mesh& mesh, const DensityField& field, const RemeshOptions& options, double scale)
      : Remesher(mesh, options, scale) {
    const auto handles = remesh_detail::live_vertices(tri_);
    for (std::size_t row = 0; row < handles.size(); ++row) {
      const int v = handles[row].idx();
      ratio_[v] = field.ratio[row];
      const float clamped = std::clamp(field.ratio[row], options.density.kappa_min, options.kappa_max);
      limit_[v] = options.collapse_length_factor * field.mean_length[row] * clamped;
    }
  }

  // kTargetLength: decisions from the sizing field and M^S's edge lengths.
  // `first_added_id`: a run's input ids are below it and never collapse (0: none protected).
  Remesher(Mesh& mesh, const SizingField& sizing, const std::vector<Vec3>& stylized, const CreaseEdges& creases,
           const RemeshOptions& options, double scale, VertexId first_added_id = 0)
      : Remesher(mesh, options, scale) {
    sizing_ = &sizing;
    creases_ = &creases;
    first_added_id_ = first_added_id;
    const auto handles = remesh_detail::live_vertices(tri_);
    stylized_.assign(tri_.n_vertices(), Vec3d(0, 0, 0));
    target_.assign(tri_.n_vertices(), 0.f);
    settled_.assign(tri_.n_vertices(), 0);
    for (std::size_t row = 0; row < handles.size(); ++row) {
      const int v = handles[row].idx();
      stylized_[v] = to_d(stylized[v]);
      target_[v] = sizing.target_length[row];
      if (!sizing.settled.empty()) settled_[v] = sizing.settled[row];
      // A collapse may not make an edge the next pass would split again.
      limit_[v] = options.split_length_factor * sizing.target_length[row];
    }
  }

  void split_pass(RemeshReport& report);
  void collapse_pass(RemeshReport& report);
  void flip_pass(RemeshReport& report);
  // Tangential relaxation of the vertices the pass's splits added.
  void relocate_new_vertices(RemeshReport& report);
  // kTargetLength passes: at most `max_collapses` collapses; splits up to `max_splits`.
  std::size_t collapse_short_edges(RemeshReport& report, std::size_t max_collapses);
  void split_long_edges(RemeshReport& report, std::size_t max_splits);

 private:
  Remesher(Mesh& mesh, const RemeshOptions& options, double scale)
      : mesh_(mesh), tri_(mesh.tri()), options_(options) {
    ratio_.assign(tri_.n_vertices(), std::numeric_limits<float>::quiet_NaN());
    limit_.assign(tri_.n_vertices(), 0.f);
    min_split_length_ = 2.0 * options.min_edge_length * scale;
    // Faces below a 2e-6 relative side are treated as zero-area (float
    // positions carry ~1e-7 relative error).
    min_area2_ = (2e-6 * scale) * (2e-6 * scale);
    normal_cos_ = std::cos(options.max_normal_change_degrees * kRadiansPerDegree);
    dihedral_cos_ = std::cos(options.max_flip_dihedral_degrees * kRadiansPerDegree);
    min_angle_ = options.min_angle_degrees * kRadiansPerDegree;
  }

  Vec3d point(VH v) const { return to_d(tri_.point(v)); }
  double length(EH e) const { return (point(tri_.to_vertex_handle(tri_.halfedge_handle(e, 0))) -
                                      point(tri_.from_vertex_handle(tri_.halfedge_handle(e, 0)))).norm(); }
  bool collapse_selected(VH v) const;
  std::vector<std::pair<double, EH>> split_candidates(RemeshReport& report) const;
  bool split_ok(EH e, const Vec3d& mid) const;
  VH split_edge(EH e, RemeshReport& report);  // invalid when split_ok refused it
  bool try_collapse_vertex(VH v, RemeshReport& report);
  bool try_collapse_edge(EH e, RemeshReport& report);
  double stylized_length(EH e) const;
  double relative_length(EH e) const;
  double bend_target(EH e) const;  // h of the edge's own bend (infinite on a boundary or without edge_bends)
  bool is_crease(EH e) const;      // in creases_ (see RemeshOptions::crease_degrees)
  bool splittable(EH e) const { return !tri_.status(e).deleted() && length(e) >= min_split_length_; }
  // Both ends settled (the loss pushes neither steadily): no split starts here.
  bool settled(EH e) const {
    const HH h = tri_.halfedge_handle(e, 0);
    return settled_[tri_.from_vertex_handle(h).idx()] && settled_[tri_.to_vertex_handle(h).idx()];
  }
  // A run may collapse away only vertices it added whose region has settled.
  bool removable(VH v) const {
    return first_added_id_ == 0 || (mesh_.id(v) >= first_added_id_ && settled_[v.idx()]);
  }
  // Red-green closure of an ordered edge selection, within max_splits.
  std::vector<EH> close_red_green(const std::vector<EH>& selected, std::size_t max_splits) const;
  // Splits `edges` (midpoints); faces split on all three edges take the 1:4 pattern.
  void split_red_green(const std::vector<EH>& edges, const std::vector<char>& on_crease, RemeshReport& report);
  bool collapse_ok(HH h) const;
  bool flip_ok(EH e) const;
  std::array<VH, 4> flip_quad(EH e) const;

  Mesh& mesh_;
  TriMesh& tri_;
  const RemeshOptions& options_;
  std::vector<float> ratio_;  // Kbar/K of M^S by base handle index
  std::vector<float> limit_;  // longest edge a collapse may create around a vertex
  std::vector<Vec3d> stylized_;  // kTargetLength: M^S positions by handle (new vertices: midpoints)
  std::vector<float> target_;    // kTargetLength: target edge length by handle
  const SizingField* sizing_ = nullptr;  // kTargetLength: for edge bend targets (outlives the Remesher)
  const CreaseEdges* creases_ = nullptr;  // kTargetLength: the run's creases (outlive the Remesher)
  std::unordered_set<VertexId> regular_;  // red_green: midpoints with red faces only (not relocated)
  std::vector<char> settled_;  // kTargetLength: the loss no longer pushes here (SizingField::settled), by handle
  VertexId first_added_id_ = 0;  // kTargetLength: ids below are the run input's, never collapsed
  double min_split_length_ = 0.0;
  double min_area2_ = 0.0;
  double normal_cos_ = 0.5;
  double dihedral_cos_ = 0.0;
  double min_angle_ = 0.0;  // radians
};

// ---- split ---------------------------------------------------------------

std::vector<std::pair<double, EH>> Remesher::split_candidates(RemeshReport& report) const {
  std::vector<char> marked(tri_.n_edges(), 0);
  std::vector<std::pair<double, EH>> out;
  for (auto v : tri_.vertices()) {
    if (!(ratio_[v.idx()] <= options_.alpha)) continue;
    for (auto e : v.edges()) {
      if (marked[e.idx()]) continue;
      marked[e.idx()] = 1;
      ++report.split_candidates;
      const double len = length(e);
      if (len >= min_split_length_) out.emplace_back(len, e);
    }
  }
  // Longest first, so that the vertex cap cuts the least useful splits.
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second.idx() < b.second.idx());
  });
  return out;
}

// A midpoint split is planar, but in float a sliver's halves can round to
// zero area: skip those.
bool Remesher::split_ok(EH e, const Vec3d& mid) const {
  for (int side = 0; side < 2; ++side) {
    const HH h = tri_.halfedge_handle(e, side);
    if (tri_.is_boundary(h)) continue;
    const Vec3d a = point(tri_.from_vertex_handle(h)), b = point(tri_.to_vertex_handle(h));
    const Vec3d c = point(tri_.to_vertex_handle(tri_.next_halfedge_handle(h)));
    if (area_normal(a, mid, c).norm() <= min_area2_ || area_normal(mid, b, c).norm() <= min_area2_) return false;
  }
  return true;
}

VH Remesher::split_edge(EH e, RemeshReport& report) {
  const HH h = tri_.halfedge_handle(e, 0);
  const VH a = tri_.from_vertex_handle(h), b = tri_.to_vertex_handle(h);
  const Vec3 mid = (tri_.point(a) + tri_.point(b)) * 0.5f;
  if (!split_ok(e, to_d(mid))) return VH();
  // Mesh::add_vertex hands out the fresh id, so next_id stays right.
  const VH v = mesh_.add_vertex(mid);
  tri_.set_color(v, (tri_.color(a) + tri_.color(b)) * 0.5f);
  tri_.split(e, v);
  ratio_.push_back(std::numeric_limits<float>::quiet_NaN());
  limit_.push_back(0.5f * (limit_[a.idx()] + limit_[b.idx()]));
  if (!target_.empty()) {
    stylized_.push_back(0.5 * (stylized_[a.idx()] + stylized_[b.idx()]));
    target_.push_back(0.5f * (target_[a.idx()] + target_[b.idx()]));
    settled_.push_back(0);  // just added: not collapsed in the pass that made it
  }
  report.splits.push_back({mesh_.id(v), {mesh_.id(a), mesh_.id(b)}, mid});
  return v;
}

void Remesher::split_pass(RemeshReport& report) {
  for (const auto& [len, e] : split_candidates(report)) {
    if (tri_.n_vertices() >= options_.max_vertices) break;
    split_edge(e, report);
  }
}

// ---- collapse ------------------------------------------------------------

bool Remesher::collapse_selected(VH v) const {
  const float r = ratio_[v.idx()];
  if (std::isnan(r)) return false;
  return options_.collapse_rule == CollapseRule::kFlat ? r >= options_.beta : r <= options_.beta;
}

// Topology by OpenMesh; geometry here: the survivor's new edges stay under the
// local limit, and every face that survives keeps its orientation and area.
bool Remesher::collapse_ok(HH h) const {
  if (!tri_.is_collapse_ok(h)) return false;
  const VH u = tri_.from_vertex_handle(h), w = tri_.to_vertex_handle(h);
  // A boundary vertex merged into the interior would pull the boundary inwards.
  if (tri_.is_boundary(u) && !tri_.is_boundary(tri_.edge_handle(h))) return false;
  const double limit = std::min(limit_[u.idx()], limit_[w.idx()]);
  const Vec3d pw = point(w);
  for (auto x : tri_.vv_range(u)) {
    if (x != w && (point(x) - pw).norm() > limit) return false;
  }
  const FH f0 = tri_.face_handle(h), f1 = tri_.face_handle(tri_.opposite_halfedge_handle(h));
  double angle_before = M_PI, angle_after = M_PI;
  for (auto f : tri_.vf_range(u)) {
    if (f == f0 || f == f1) continue;
    Vec3d before[3], after[3];
    int k = 0;
    for (auto x : tri_.fv_range(f)) {
      before[k] = point(x);
      after[k] = x == u ? pw : before[k];
      ++k;
    }
    const Vec3d n_before = area_normal(before[0], before[1], before[2]);
    const Vec3d n_after = area_normal(after[0], after[1], after[2]);
    if (!normal_kept(n_before, n_after, min_area2_, normal_cos_)) return false;
    angle_before = std::min(angle_before, min_angle(before[0], before[1], before[2]));
    angle_after = std::min(angle_after, min_angle(after[0], after[1], after[2]));
  }
  return angle_after >= std::min(angle_before, min_angle_);
}

// The shortest edge that passes the checks; the neighbour survives.
bool Remesher::try_collapse_vertex(VH v, RemeshReport& report) {
  std::vector<std::pair<double, HH>> outgoing;
  for (auto h : tri_.voh_range(v)) outgoing.emplace_back(length(tri_.edge_handle(h)), h);
  std::sort(outgoing.begin(), outgoing.end(),
            [](const auto& a, const auto& b) { return a.first < b.first || (a.first == b.first && a.second.idx() < b.second.idx()); });
  for (const auto& [len, h] : outgoing) {
    if (!collapse_ok(h)) continue;
    const VH w = tri_.to_vertex_handle(h);
    report.collapses.push_back({mesh_.id(v), mesh_.id(w), tri_.point(w)});
    tri_.collapse(h);
    return true;
  }
  return false;
}

void Remesher::collapse_pass(RemeshReport& report) {
  std::vector<std::pair<double, VH>> candidates;
  for (auto v : tri_.vertices()) {
    if (!collapse_selected(v)) continue;
    double shortest = std::numeric_limits<double>::infinity();
    for (auto e : v.edges()) shortest = std::min(shortest, length(e));
    candidates.emplace_back(shortest, v);
  }
  report.collapse_candidates = candidates.size();
  // Smallest edges first (paper: "collapse the smallest edge").
  std::sort(candidates.begin(), candidates.end(),
            [](const auto& a, const auto& b) { return a.first < b.first || (a.first == b.first && a.second.idx() < b.second.idx()); });
  for (const auto& [len, v] : candidates) {
    if (!tri_.status(v).deleted()) try_collapse_vertex(v, report);
  }
}

// ---- target-length passes (SizingRule::kTargetLength) ----------------------

double Remesher::stylized_length(EH e) const {
  const HH h = tri_.halfedge_handle(e, 0);
  return (stylized_[tri_.to_vertex_handle(h).idx()] - stylized_[tri_.from_vertex_handle(h).idx()]).norm();
}

double Remesher::bend_target(EH e) const {
  if (!sizing_ || !options_.sizing.edge_bends || tri_.is_boundary(e)) return std::numeric_limits<double>::infinity();
  Vec3d normal[2], centroid[2];
  for (int side = 0; side < 2; ++side) {
    const HH h = tri_.halfedge_handle(e, static_cast<unsigned>(side));
    const Vec3d a = stylized_[tri_.from_vertex_handle(h).idx()], b = stylized_[tri_.to_vertex_handle(h).idx()];
    const Vec3d c = stylized_[tri_.to_vertex_handle(tri_.next_halfedge_handle(h)).idx()];
    normal[side] = OpenMesh::cross(b - a, c - a);
    centroid[side] = (a + b + c) / 3.0;
  }
  const double angle = std::atan2(OpenMesh::cross(normal[0], normal[1]).norm(), OpenMesh::dot(normal[0], normal[1]));
  const double spacing = (centroid[0] - centroid[1]).norm();
  return spacing > 0 ? sizing_->target_for(angle / spacing) : std::numeric_limits<double>::infinity();
}

// An edge's M^S length over the smallest of its ends' targets and its bend's.
double Remesher::relative_length(EH e) const {
  const HH h = tri_.halfedge_handle(e, 0);
  const double target = std::min({static_cast<double>(target_[tri_.to_vertex_handle(h).idx()]),
                                  static_cast<double>(target_[tri_.from_vertex_handle(h).idx()]), bend_target(e)});
  return target > 0 ? stylized_length(e) / target : 0.0;
}

// Either direction that passes the checks; the shorter-target end survives
// (it sits where the surface bends more).
bool Remesher::try_collapse_edge(EH e, RemeshReport& report) {
  HH h = tri_.halfedge_handle(e, 0);
  if (target_[tri_.to_vertex_handle(h).idx()] > target_[tri_.from_vertex_handle(h).idx()]) {
    h = tri_.opposite_halfedge_handle(h);
  }
  for (HH candidate : {h, tri_.opposite_halfedge_handle(h)}) {
    if (!removable(tri_.from_vertex_handle(candidate)) || !collapse_ok(candidate)) continue;
    const VH u = tri_.from_vertex_handle(candidate), w = tri_.to_vertex_handle(candidate);
    report.collapses.push_back({mesh_.id(u), mesh_.id(w), tri_.point(w)});
    tri_.collapse(candidate);
    return true;
  }
  return false;
}

std::size_t Remesher::collapse_short_edges(RemeshReport& report, std::size_t max_collapses) {
  std::vector<std::pair<double, EH>> candidates;
  for (auto e : tri_.edges()) {
    const double r = relative_length(e);
    if (r < options_.collapse_short_factor) candidates.emplace_back(r, e);
  }
  report.collapse_candidates = candidates.size();
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.first < b.first || (a.first == b.first && a.second.idx() < b.second.idx());
  });
  std::size_t done = 0;
  for (const auto& [r, e] : candidates) {
    if (done >= max_collapses) break;
    if (tri_.status(e).deleted()) continue;
    if (try_collapse_edge(e, report)) ++done;
  }
  return done;
}

bool Remesher::is_crease(EH e) const {
  if (!creases_ || creases_->empty()) return false;
  const HH h = tri_.halfedge_handle(e, 0);
  return creases_->count(crease_key(mesh_.id(tri_.from_vertex_handle(h)), mesh_.id(tri_.to_vertex_handle(h)))) > 0;
}

void Remesher::split_long_edges(RemeshReport& report, std::size_t max_splits) {
  struct Candidate {
    bool crease;
    double relative;
    EH e;
  };
  std::vector<Candidate> candidates;
  for (auto e : tri_.edges()) {
    if (!splittable(e) || settled(e)) continue;
    const double r = relative_length(e);
    const bool crease = is_crease(e);
    if (r > options_.split_length_factor || (crease && r > 1.0)) candidates.push_back({crease, r, e});
  }
  report.split_candidates = candidates.size();
  // Creases first, then longest relative to its target: the budget goes where it is most short.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.crease != b.crease) return a.crease;
    return a.relative > b.relative || (a.relative == b.relative && a.e.idx() < b.e.idx());
  });
  if (options_.red_green) {
    std::vector<EH> selected;
    std::vector<char> on_crease(tri_.n_edges(), 0);
    for (const Candidate& c : candidates) selected.push_back(c.e), on_crease[c.e.idx()] = c.crease;
    split_red_green(close_red_green(selected, max_splits), on_crease, report);
    return;
  }
  for (const Candidate& c : candidates) {
    if (report.splits.size() >= max_splits || tri_.n_vertices() >= options_.max_vertices) break;
    const std::size_t before = report.splits.size();
    split_edge(c.e, report);
    if (c.crease && report.splits.size() > before) report.splits.back().on_crease = true;
  }
}

// Takes `selected` in order; each taken edge's faces that now have two
// edges taken take their third (and so on), so no face is split on exactly
// two edges unless the budget ends the chain.
std::vector<EH> Remesher::close_red_green(const std::vector<EH>& selected, std::size_t max_splits) const {
  const std::size_t room =
      std::min(max_splits, options_.max_vertices - std::min(options_.max_vertices, tri_.n_vertices()));
  std::vector<char> taken(tri_.n_edges(), 0);
  std::vector<EH> out;
  auto take = [&](EH e) {
    if (taken[e.idx()] || out.size() >= room) return false;
    taken[e.idx()] = 1;
    out.push_back(e);
    return true;
  };
  for (EH first : selected) {
    if (out.size() >= room) break;
    std::vector<EH> pending;
    if (take(first)) pending.push_back(first);
    while (!pending.empty()) {
      const EH e = pending.back();
      pending.pop_back();
      for (int side = 0; side < 2; ++side) {
        const HH h = tri_.halfedge_handle(e, static_cast<unsigned>(side));
        if (tri_.is_boundary(h)) continue;
        const EH e1 = tri_.edge_handle(tri_.next_halfedge_handle(h));
        const EH e2 = tri_.edge_handle(tri_.prev_halfedge_handle(h));
        if (taken[e1.idx()] == taken[e2.idx()]) continue;  // none or both of the others
        const EH third = taken[e1.idx()] ? e2 : e1;
        if (splittable(third) && take(third)) pending.push_back(third);
      }
    }
  }
  return out;
}

void Remesher::split_red_green(const std::vector<EH>& edges, const std::vector<char>& on_crease, RemeshReport& report) {
  std::vector<char> taken(tri_.n_edges(), 0);
  for (EH e : edges) taken[e.idx()] = 1;
  // Red faces: corners v0 v1 v2 and the edges opposite them, before any split.
  struct Red {
    std::array<VH, 3> corner;
    std::array<EH, 3> opposite;
  };
  std::vector<Red> red;
  std::vector<int> red_sides(tri_.n_edges(), 0), sides(tri_.n_edges(), 0);
  for (auto f : tri_.faces()) {
    const HH h0 = tri_.halfedge_handle(f), h1 = tri_.next_halfedge_handle(h0), h2 = tri_.next_halfedge_handle(h1);
    const std::array<EH, 3> e{tri_.edge_handle(h0), tri_.edge_handle(h1), tri_.edge_handle(h2)};
    for (EH x : e) ++sides[x.idx()];
    if (!taken[e[0].idx()] || !taken[e[1].idx()] || !taken[e[2].idx()]) continue;
    for (EH x : e) ++red_sides[x.idx()];
    // h_i runs from v_i to v_{i+1}: the corner opposite e_i is v_{i+2}.
    red.push_back({{tri_.to_vertex_handle(h1), tri_.to_vertex_handle(h2), tri_.to_vertex_handle(h0)}, e});
  }
  std::unordered_map<int, VH> midpoint;  // by the split edge's index
  for (EH e : edges) {
    const VH v = split_edge(e, report);
    if (!v.is_valid()) continue;
    midpoint.emplace(e.idx(), v);
    report.splits.back().on_crease = on_crease[e.idx()];
    if (red_sides[e.idx()] == sides[e.idx()]) regular_.insert(report.splits.back().id);
  }
  // The first of a red face's three splits joined its midpoint to the
  // opposite corner; flipping that edge gives the four similar triangles.
  auto split_all = [&](const Red& r) {
    return std::all_of(r.opposite.begin(), r.opposite.end(), [&](EH e) { return midpoint.count(e.idx()) > 0; });
  };
  for (const Red& r : red) {
    if (!split_all(r)) continue;  // a refused split: the face stays as its splits left it
    for (int i = 0; i < 3; ++i) {
      const HH h = tri_.find_halfedge(midpoint.at(r.opposite[i].idx()), r.corner[i]);
      if (!h.is_valid()) continue;
      const EH diagonal = tri_.edge_handle(h);
      if (tri_.is_flip_ok(diagonal)) tri_.flip(diagonal);
      break;
    }
  }
}

// Each new interior vertex moves to its one-ring centroid's projection on
// its tangent plane, unless a face around it would turn by more than the
// normal limit or get a smaller angle than it has.
void Remesher::relocate_new_vertices(RemeshReport& report) {
  std::unordered_map<VertexId, VH> handle_of;
  for (auto v : tri_.vertices()) handle_of.emplace(mesh_.id(v), v);
  for (SplitRecord& split : report.splits) {
    const auto found = handle_of.find(split.id);
    if (found == handle_of.end() || tri_.is_boundary(found->second) || split.on_crease) continue;
    if (regular_.count(split.id)) continue;  // a 1:4 midpoint: its triangles are its parents', halved
    const VH v = found->second;
    Vec3d centroid(0, 0, 0), normal(0, 0, 0);
    int degree = 0;
    for (auto x : tri_.vv_range(v)) centroid += point(x), ++degree;
    std::vector<std::array<VH, 3>> faces;
    for (auto f : tri_.vf_range(v)) {
      std::array<VH, 3> c;
      int k = 0;
      for (auto x : tri_.fv_range(f)) c[k++] = x;
      faces.push_back(c);
      normal += area_normal(point(c[0]), point(c[1]), point(c[2]));
    }
    if (degree == 0 || normal.norm() <= 0) continue;
    normal /= normal.norm();
    const Vec3d p = point(v), step = centroid / degree - p;
    const Vec3d moved = p + step - normal * OpenMesh::dot(step, normal);
    auto corner = [&](VH x) { return x == v ? moved : point(x); };
    bool ok = true;
    double angle_before = M_PI, angle_after = M_PI;
    for (const auto& c : faces) {
      const Vec3d before = area_normal(point(c[0]), point(c[1]), point(c[2]));
      const Vec3d after = area_normal(corner(c[0]), corner(c[1]), corner(c[2]));
      ok = ok && normal_kept(before, after, min_area2_, normal_cos_);
      angle_before = std::min(angle_before, min_angle(point(c[0]), point(c[1]), point(c[2])));
      angle_after = std::min(angle_after, min_angle(corner(c[0]), corner(c[1]), corner(c[2])));
    }
    if (ok && angle_after >= angle_before) {
      split.position = Vec3(static_cast<float>(moved[0]), static_cast<float>(moved[1]), static_cast<float>(moved[2]));
      tri_.set_point(v, split.position);
    }
  }
}

// ---- flip ----------------------------------------------------------------

// {v0, v1, c, d}: the edge v1->v0 (halfedge 0), and the opposite corners of
// its faces (v1, v0, c) and (v0, v1, d). After a flip the edge is c-d.
std::array<VH, 4> Remesher::flip_quad(EH e) const {
  const HH h0 = tri_.halfedge_handle(e, 0), h1 = tri_.halfedge_handle(e, 1);
  return {tri_.to_vertex_handle(h0), tri_.to_vertex_handle(h1), tri_.to_vertex_handle(tri_.next_halfedge_handle(h0)),
          tri_.to_vertex_handle(tri_.next_halfedge_handle(h1))};
}

// Palfinger's check: the new faces' normals agree with the mean normal of the
// old two. Added: no flip across a crease (see max_flip_dihedral_degrees).
bool Remesher::flip_ok(EH e) const {
  if (!tri_.is_flip_ok(e)) return false;
  const auto [v0, v1, c, d] = flip_quad(e);
  const Vec3d p0 = point(v0), p1 = point(v1), pc = point(c), pd = point(d);
  const Vec3d n0 = area_normal(p1, p0, pc), n1 = area_normal(p0, p1, pd);
  if (n0.norm() <= 0.0 || n1.norm() <= 0.0) return false;
  const Vec3d u0 = n0 / n0.norm(), u1 = n1 / n1.norm();
  if (OpenMesh::dot(u0, u1) < dihedral_cos_) return false;
  const Vec3d mean = u0 + u1;
  if (!normal_kept(mean, area_normal(p1, pd, pc), min_area2_, normal_cos_) ||
      !normal_kept(mean, area_normal(pd, p0, pc), min_area2_, normal_cos_)) {
    return false;
  }
  const double angle_before = std::min(min_angle(p1, p0, pc), min_angle(p0, p1, pd));
  const double angle_after = std::min(min_angle(p1, pd, pc), min_angle(pd, p0, pc));
  return angle_after >= std::min(angle_before, min_angle_);
}

void Remesher::flip_pass(RemeshReport& report) {
  // Valence errors once (Eq. 17), not four circulations per edge.
  std::vector<int> error(tri_.n_vertices(), 0);
  for (auto v : tri_.vertices()) error[v.idx()] = valence_error(tri_, v);
  std::vector<std::pair<int, EH>> candidates;
  for (auto e : tri_.edges()) {
    if (tri_.is_boundary(e)) continue;
    const auto q = flip_quad(e);
    // Eq. 18 with dw = -1 on the old edge's ends and +1 on the new edge's.
    const int delta = 4 - 2 * (error[q[0].idx()] + error[q[1].idx()]) + 2 * (error[q[2].idx()] + error[q[3].idx()]);
    if (delta < 0) candidates.emplace_back(delta, e);
  }
  report.flip_candidates = candidates.size();
  std::stable_sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Independent set: a flip touches four vertices; none may be shared with an
  // applied flip, so every applied flip's Delta Phi is exactly the ranked one.
  std::vector<char> touched(tri_.n_vertices(), 0);
  for (const auto& [delta, e] : candidates) {
    const auto q = flip_quad(e);
    if (std::any_of(q.begin(), q.end(), [&](VH v) { return touched[v.idx()] != 0; })) continue;
    if (!flip_ok(e)) continue;
    for (VH v : q) touched[v.idx()] = 1;
    tri_.flip(e);
    report.flips.push_back({{mesh_.id(q[0]), mesh_.id(q[1])}, {mesh_.id(q[2]), mesh_.id(q[3])},
                            {tri_.point(q[2]), tri_.point(q[3])}});
  }
}

double largest_side(const Mesh& mesh) {
  const BoundingBox box = bounding_box(mesh);
  const Vec3 size = box.max - box.min;
  const double side = std::max({size[0], size[1], size[2]});
  return side > 0.0 ? side : 1.0;
}

void require_range(bool ok, const std::string& what) {
  if (!ok) throw ConfigError("remesh option " + what);
}

}  // namespace

void validate(const RemeshOptions& o) {
  validate(o.density);
  validate(o.sizing);
  require_range(o.budget_factor >= 1.f && o.budget_factor <= 64.f,
                "budget_factor must be in [1, 64] (a multiple of the input's vertex count), got " +
                    std::to_string(o.budget_factor));
  require_range(o.growth_per_pass > 0.f && o.growth_per_pass <= 4.f,
                "growth_per_pass must be in (0, 4], got " + std::to_string(o.growth_per_pass));
  require_range(o.split_length_factor > 1.f && o.split_length_factor <= 10.f,
                "split_length_factor must be in (1, 10], got " + std::to_string(o.split_length_factor));
  require_range(o.collapse_short_factor > 0.f && o.collapse_short_factor < 1.f,
                "collapse_short_factor must be in (0, 1), got " + std::to_string(o.collapse_short_factor));
  require_range(o.max_collapse_fraction >= 0.f && o.max_collapse_fraction <= 1.f,
                "max_collapse_fraction must be in [0, 1], got " + std::to_string(o.max_collapse_fraction));
  require_range(o.alpha > 0.f && o.alpha < 1.f, "alpha must be in (0, 1), got " + std::to_string(o.alpha));
  if (o.collapse_rule == CollapseRule::kFlat) {
    require_range(o.beta > 1.f, "beta must be > 1 with the flat collapse rule (Kbar/K >= beta selects flat regions), got " +
                                    std::to_string(o.beta));
  } else {
    require_range(o.beta > 0.f && o.beta <= o.alpha,
                  "beta must be in (0, alpha] with the literal collapse rule, got " + std::to_string(o.beta));
  }
  require_range(o.kappa_max >= 1.f && std::isfinite(o.kappa_max), "kappa_max must be finite and >= 1, got " +
                                                                      std::to_string(o.kappa_max));
  require_range(o.collapse_length_factor > 0.f && std::isfinite(o.collapse_length_factor),
                "collapse_length_factor must be finite and > 0, got " + std::to_string(o.collapse_length_factor));
  require_range(o.min_edge_length >= 0.f && o.min_edge_length < 1.f,
                "min_edge_length must be in [0, 1) (a fraction of the bounding box), got " +
                    std::to_string(o.min_edge_length));
  require_range(o.max_normal_change_degrees > 0.f && o.max_normal_change_degrees <= 90.f,
                "max_normal_change_degrees must be in (0, 90], got " + std::to_string(o.max_normal_change_degrees));
  require_range(o.min_angle_degrees >= 0.f && o.min_angle_degrees < 60.f,
                "min_angle_degrees must be in [0, 60), got " + std::to_string(o.min_angle_degrees));
  require_range(o.crease_degrees > 0.f && o.crease_degrees <= 180.f,
                "crease_degrees must be in (0, 180] (180: no creases), got " + std::to_string(o.crease_degrees));
  require_range(o.max_flip_dihedral_degrees >= 0.f && o.max_flip_dihedral_degrees <= 180.f,
                "max_flip_dihedral_degrees must be in [0, 180], got " + std::to_string(o.max_flip_dihedral_degrees));
}

std::size_t vertex_budget(std::size_t input_vertices, const RemeshOptions& options, std::size_t input_edges) {
  const double budget = std::ceil(static_cast<double>(options.budget_factor) * static_cast<double>(input_vertices));
  std::size_t capped = std::min(options.max_vertices, static_cast<std::size_t>(budget));
  if (input_edges > 0) {
    // factor / 4 of the input's 1:4 subdivision count: factor x V on a closed
    // mesh (V + E = 4V - 6), proportionally less on an open one.
    const double subdivided = static_cast<double>(input_vertices + input_edges);
    capped = std::min(capped, static_cast<std::size_t>(std::ceil(options.budget_factor / 4.0 * subdivided)));
  }
  return capped;
}

std::size_t pass_target_vertices(std::size_t current_vertices, std::size_t input_vertices,
                                 const RemeshOptions& options, std::size_t input_edges) {
  const double grown = std::ceil(static_cast<double>(current_vertices) * (1.0 + options.growth_per_pass));
  return std::min(vertex_budget(input_vertices, options, input_edges), static_cast<std::size_t>(grown));
}

namespace {

// kTargetLength: collapses first (they free budget), then splits up to the
// pass's target count, then flips.
void target_length_pass(Mesh& base, const at::Tensor& stylized_positions, const RemeshOptions& options,
                        std::size_t input_vertices, std::size_t input_edges, const CreaseEdges* run_creases,
                        const InputSpacing* spacing, const SurfaceReading* reading, RemeshReport& report) {
  const std::size_t n = base.n_vertices();
  report.vertex_budget = vertex_budget(input_vertices, options, input_edges);
  report.target_vertices = pass_target_vertices(n, input_vertices, options, input_edges);
  const SizingField sizing =
      compute_sizing(base, stylized_positions, report.target_vertices, options.sizing, spacing, reading);
  const std::vector<Vec3> stylized =
      remesh_detail::positions_by_handle(base.tri(), stylized_positions, "stylized positions");
  // A static pass finds the creases of the mesh it is given.
  const CreaseEdges creases = run_creases ? CreaseEdges() : find_creases(base, options.crease_degrees);
  Remesher remesher(base, sizing, stylized, run_creases ? *run_creases : creases, options, largest_side(base),
                    reading ? reading->first_added_id : 0);
  std::size_t collapsed = 0;
  if (options.collapse) {
    collapsed = remesher.collapse_short_edges(
        report, static_cast<std::size_t>(options.max_collapse_fraction * static_cast<float>(n)));
  }
  const std::size_t after_collapses = n - collapsed;
  if (options.split && report.target_vertices > after_collapses) {
    remesher.split_long_edges(report, report.target_vertices - after_collapses);
  }
  if (options.flip) remesher.flip_pass(report);
  if (options.relocate) remesher.relocate_new_vertices(report);
}

// kPaper: section 3.4's thresholds, splits capped by the run's vertex budget
// (the paper has none; without it every pass may split a third of the edges).
void paper_pass(Mesh& base, const at::Tensor& stylized_positions, const RemeshOptions& options,
                std::size_t input_vertices, std::size_t input_edges, RemeshReport& report) {
  const DensityField field = compute_density(base, stylized_positions, options.density);
  RemeshOptions capped = options;
  report.vertex_budget = vertex_budget(input_vertices, options, input_edges);
  capped.max_vertices = std::max(base.n_vertices(), report.vertex_budget);
  Remesher remesher(base, field, capped, largest_side(base));
  if (options.split) remesher.split_pass(report);
  if (options.collapse) remesher.collapse_pass(report);
  if (options.flip) remesher.flip_pass(report);
}

}  // namespace

RemeshReport remesh(Mesh& base, const at::Tensor& stylized_positions, const RemeshOptions& options,
                    std::size_t input_vertices, std::size_t input_edges, const CreaseEdges* creases,
                    const InputSpacing* spacing, const SurfaceReading* reading) {
  const auto start = std::chrono::steady_clock::now();
  validate(options);
  remesh_detail::require_finite_points(base.tri(), "base mesh");
  RemeshReport report;
  report.vertices_before = base.n_vertices();
  report.faces_before = base.n_faces();
  if (input_vertices == 0) input_vertices = base.n_vertices(), input_edges = base.n_edges();
  if (options.sizing_rule == SizingRule::kTargetLength) {
    target_length_pass(base, stylized_positions, options, input_vertices, input_edges, creases, spacing, reading,
                       report);
  } else {
    paper_pass(base, stylized_positions, options, input_vertices, input_edges, report);
  }
  if (!report.collapses.empty()) base.garbage_collection();
  report.vertices_after = base.n_vertices();
  report.faces_after = base.n_faces();
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

namespace {

// Each split vertex gets the mean of its parents' values (when both have one).
void carry_means(std::vector<VertexId>& ids, std::vector<float>& values, const RemeshReport& report) {
  std::unordered_map<VertexId, float> value_of;
  value_of.reserve(ids.size() + report.splits.size());
  for (std::size_t i = 0; i < ids.size(); ++i) value_of.emplace(ids[i], values[i]);
  for (const SplitRecord& s : report.splits) {
    const auto a = value_of.find(s.parents[0]), b = value_of.find(s.parents[1]);
    if (a == value_of.end() || b == value_of.end()) continue;
    const float mean = 0.5f * (a->second + b->second);
    value_of.emplace(s.id, mean);
    ids.push_back(s.id);
    values.push_back(mean);
  }
}

}  // namespace

void carry_over(TargetLengths& targets, const RemeshReport& report) {
  carry_means(targets.ids, targets.lengths, report);
}

void carry_over(InputSpacing& spacing, const RemeshReport& report) {
  carry_means(spacing.ids, spacing.lengths, report);
}

namespace {

// Of h's face, on the mesh's own positions (zero for a degenerate face).
Vec3d unit_face_normal(const TriMesh& tri, HH h) {
  const Vec3d n = area_normal(to_d(tri.point(tri.from_vertex_handle(h))), to_d(tri.point(tri.to_vertex_handle(h))),
                              to_d(tri.point(tri.to_vertex_handle(tri.next_halfedge_handle(h)))));
  const double len = n.norm();
  return len > 0 ? n / len : Vec3d(0, 0, 0);
}

}  // namespace

std::pair<VertexId, VertexId> crease_key(VertexId a, VertexId b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

CreaseEdges find_creases(const Mesh& mesh, float crease_degrees) {
  CreaseEdges out;
  if (crease_degrees >= 180.f) return out;
  const TriMesh& tri = mesh.tri();
  // Flat within 0.1 degree, i.e. coplanar up to rounding: a decimated curved
  // surface has no such pair (within 1 degree, the horse had 2 "creases" and
  // lost 1.7 Chamfer to them, docs/method.md), flat-faceted models have them.
  const double flat_cos = std::cos(0.1 * kRadiansPerDegree), crease_cos = std::cos(crease_degrees * kRadiansPerDegree);
  // A side continues flat when a neighbour across one of its other edges is
  // coplanar, or when both those edges are creases too: a flat-faceted
  // model's facet may be a single triangle.
  auto continues_flat = [&](HH side) {
    const Vec3d n = unit_face_normal(tri, side);
    int sharp = 0;
    for (HH other : {tri.next_halfedge_handle(side), tri.prev_halfedge_handle(side)}) {
      const HH across = tri.opposite_halfedge_handle(other);
      if (tri.is_boundary(across)) continue;
      const double c = OpenMesh::dot(n, unit_face_normal(tri, across));
      if (c > flat_cos) return true;
      sharp += c <= crease_cos;
    }
    return sharp == 2;
  };
  for (auto e : tri.edges()) {
    if (tri.is_boundary(e)) continue;
    const HH h0 = tri.halfedge_handle(e, 0), h1 = tri.halfedge_handle(e, 1);
    if (OpenMesh::dot(unit_face_normal(tri, h0), unit_face_normal(tri, h1)) > crease_cos) continue;
    if (continues_flat(h0) && continues_flat(h1)) {
      out.insert(crease_key(mesh.id(tri.from_vertex_handle(h0)), mesh.id(tri.to_vertex_handle(h0))));
    }
  }
  return out;
}

void carry_over(CreaseEdges& creases, const RemeshReport& report) {
  for (const SplitRecord& s : report.splits) {
    if (!s.on_crease || creases.erase(crease_key(s.parents[0], s.parents[1])) == 0) continue;
    creases.insert(crease_key(s.parents[0], s.id));
    creases.insert(crease_key(s.id, s.parents[1]));
  }
}

}  // namespace r3m
