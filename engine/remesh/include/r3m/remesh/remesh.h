#pragma once
/// One adaptive remesh pass (paper 3.4 as decided in METHOD-NOTES
/// "Remeshing"): decisions from the stylized mesh M^S's density field,
/// operations (split, collapse, flip, in that order) applied to the base mesh M.
#include <ATen/core/Tensor.h>

#include <array>
#include <cstddef>
#include <set>
#include <vector>

#include "r3m/mesh/mesh.h"
#include "r3m/remesh/density.h"
#include "r3m/remesh/sizing.h"

namespace r3m {

/// Which vertices the collapse operation selects.
enum class CollapseRule {
  /// Kbar/K >= beta with beta > 1: flat, low-complexity regions (METHOD-NOTES default).
  kFlat,
  /// Kbar/K <= beta with beta < alpha: the literal section 3.4 formula.
  kLiteral,
};

/// What selects the edges to split and collapse.
enum class SizingRule {
  /// Edge-length targets from the curvature of M^S scaled to a vertex budget
  /// (split above split_length_factor x target, collapse below
  /// collapse_short_factor x target): the default, see docs/method.md.
  kTargetLength,
  /// Section 3.4's Kbar/K thresholds alpha and beta.
  kPaper,
};

struct RemeshOptions {
  /// Which rule selects splits and collapses (default kTargetLength).
  SizingRule sizing_rule = SizingRule::kTargetLength;
  /// Curvature floor, smoothing and shortest target of the sizing field.
  SizingOptions sizing;
  /// Vertex budget as a multiple of the input mesh's vertex count (default
  /// 3.95, in [1, 64]), capped by max_vertices and scaled down on open
  /// meshes (see vertex_budget): at the default, adaptive remeshing spends
  /// a little less than a uniform 1:4 subdivision (V + E) would.
  float budget_factor = 3.95f;
  /// Largest growth of the vertex count in one pass, as a fraction of the
  /// current count (default 0.5, in (0, 4]). With the tolerance sizing the
  /// surface decides how many vertices it needs; this only spreads a large
  /// need over several passes, most under-resolved edges first, so that
  /// later passes still have budget for detail that develops later.
  float growth_per_pass = 0.5f;
  /// kTargetLength: split edges of M^S longer than this times their target
  /// (default 4/3, Botsch-Kobbelt's isotropic remeshing bound).
  float split_length_factor = 4.f / 3.f;
  /// kTargetLength: collapse edges of M^S shorter than this times their
  /// target (default 4/5, in (0, 1)); a collapse that makes an edge above
  /// split_length_factor x target is rejected, so the two never oscillate.
  float collapse_short_factor = 0.8f;
  /// kTargetLength: most collapses in one pass as a fraction of the vertex
  /// count (default 0.005, in [0, 1]): collapses redistribute, never eat, the
  /// budget. Larger fractions moved too much of a plain region to the
  /// detail and lost normal consistency there (docs/method.md, deviation 24).
  float max_collapse_fraction = 0.005f;
  /// kPaper: split every edge adjacent to a vertex with Kbar/K <= alpha, in (0,1)
  /// (default 0.5: curvature at least twice the mean is "abnormally high").
  float alpha = 0.5f;
  /// Collapse threshold on Kbar/K (default 2: with kFlat, curvature at most half
  /// the mean; with kLiteral it must be below alpha, e.g. 0.25).
  float beta = 2.f;
  /// Which vertices collapse (default kFlat, see CollapseRule).
  CollapseRule collapse_rule = CollapseRule::kFlat;
  /// Smoothing sweeps and kappa_min of the density field (see DensityOptions).
  DensityOptions density;
  /// Ceiling of the Kbar/K clamp in the collapse length limit (default 2): the
  /// Eq. 13 targets never exceed the current lengths, so a flat region may
  /// only coarsen if its limit may grow above them; 2 allows one halving of
  /// the density per pass.
  float kappa_max = 2.f;
  /// A collapse is rejected when it makes an edge longer than this factor times
  /// the local limit (default 4/3, METHOD-NOTES).
  float collapse_length_factor = 4.f / 3.f;
  /// Splits stop once the base mesh has this many vertices (default 200000:
  /// a CPU iteration stays interactive below it).
  std::size_t max_vertices = 200000;
  /// Edges shorter than twice this are not split, as a fraction of the largest
  /// bounding-box side (default 0.002: the NSF's Fourier features cannot
  /// resolve detail much finer than 1/500 of the unit box).
  float min_edge_length = 0.002f;
  /// A collapse or flip is rejected when a new face's normal turns more than
  /// this from the normal it replaces, in degrees (default 60; 90 would only
  /// forbid outright flipped normals, 60 also keeps slivers and folds out).
  float max_normal_change_degrees = 60.f;
  /// A collapse or flip may not create a face angle below this, in degrees,
  /// unless the faces it replaces already had one as small (default 15):
  /// without it, valence-driven flips on an irregular input make slivers
  /// (the candle's smallest angle fell from 16.6 to 0.004 degrees in one pass).
  float min_angle_degrees = 15.f;
  /// An edge is not flipped when its two faces meet at more than this angle,
  /// in degrees (default 30): flipping across a crease cuts the feature off
  /// (a cube's edge) and changes the surface area.
  float max_flip_dihedral_degrees = 30.f;
  /// kTargetLength: an edge of the run's input whose faces meet at least
  /// this many degrees apart (default 60, the usual feature angle), and whose
  /// two faces each continue flat (a coplanar neighbour, within 0.1 degree,
  /// across another of their edges, or both those edges bent as much: a
  /// one-triangle facet), is a crease between planar parts, like a cube's edge. Creases are
  /// split first, down to their target (not 4/3 of it), and their new
  /// vertices stay on the crease line: vertex normals average a crease over
  /// its sides, so the sizing field cannot tell it from a flat face's
  /// diagonal. Of the shared meshes' 300-vertex decimations, candle, horse,
  /// lamp, vase and teapot have none, person 12 and suzanne 6 of ~900
  /// edges, the planar woody 71 (the edges its decimation folded over; 180 = never).
  float crease_degrees = 60.f;
  bool split = true;  ///< run the split operation
  /// Run the collapse operation (default on). kTargetLength during a run:
  /// only vertices the run added, where the loss has settled
  /// (SizingOptions::persistence_min), shorter than collapse_short_factor of
  /// their target, at most max_collapse_fraction per pass: at the budget this
  /// moves vertices from where the surface settled to where it is still
  /// pushed (a live change of guidance), and the input's own vertices, which the
  /// style field has fitted, stay (docs/method.md, deviation 19: collapsing
  /// them cost normal consistency).
  bool collapse = true;
  bool flip = false;  ///< run the flip operation (default off, see collapse)
  /// kTargetLength: move the pass's new vertices towards the centroid of
  /// their one-ring within the tangent plane, after the flips (default true):
  /// a midpoint split halves the opposite angles; this restores them
  /// (Palfinger's tangential relocation, on the new vertices only so that
  /// the NSF's inputs elsewhere stay where it learned them). Red-green's
  /// 1:4 midpoints halve no angle and stay.
  bool relocate = true;
  /// kTargetLength: red-green refinement (default true). A face with two
  /// edges to split also splits its third, and a face split on all three
  /// takes the regular 1:4 pattern (one flip inside the old face) and keeps
  /// its midpoints where they are (no relocation): where the targets ask
  /// for uniform refinement this is the 1:4 subdivision itself, where they
  /// do not, the other faces are bisected (docs/method.md deviation 23).
  bool red_green = true;
  /// During a run: place each split vertex's base position so that the
  /// style field puts it on the stylized surface its parents spanned, moving
  /// along the base normal only where the base bends there (default true;
  /// the Session applies it, a static pass ignores it; docs/method.md 15).
  bool continue_surface = true;
};

/// Edges by their ends' ids, smaller first (crease_key).
using CreaseEdges = std::set<std::pair<VertexId, VertexId>>;
std::pair<VertexId, VertexId> crease_key(VertexId a, VertexId b);

/// The creases of `mesh` at its positions (see RemeshOptions::crease_degrees;
/// none at 180). A run finds them once, on its input: a split makes two
/// coplanar faces, so later passes would see creases wherever one bends.
CreaseEdges find_creases(const Mesh& mesh, float crease_degrees);

/// A vertex added by a split, at the midpoint of its parents' base positions.
struct SplitRecord {
  VertexId id = 0;                     ///< fresh id of the new vertex
  std::array<VertexId, 2> parents{};   ///< ids of the split edge's endpoints
  Vec3 position{0.f, 0.f, 0.f};        ///< base-mesh position
  bool on_crease = false;              ///< split a crease (RemeshOptions::crease_degrees): stays on its line
};

/// An edge collapse: `removed` merged into `survivor`, which keeps its id and position.
struct CollapseRecord {
  VertexId removed = 0;
  VertexId survivor = 0;
  Vec3 position{0.f, 0.f, 0.f};  ///< survivor's base-mesh position (the marker)
};

/// An edge flip: the edge between `old_edge` became the edge between `new_edge`.
struct FlipRecord {
  std::array<VertexId, 2> old_edge{};
  std::array<VertexId, 2> new_edge{};
  std::array<Vec3, 2> new_positions{};  ///< base positions of new_edge's endpoints
};

/// What one pass did (markers for the viewer, counts for logs).
struct RemeshReport {
  std::vector<SplitRecord> splits;
  std::vector<CollapseRecord> collapses;
  std::vector<FlipRecord> flips;
  std::size_t split_candidates = 0;     ///< edges selected for splitting
  std::size_t collapse_candidates = 0;  ///< vertices selected for collapsing
  std::size_t flip_candidates = 0;      ///< edges whose flip would lower Phi
  std::size_t vertices_before = 0, faces_before = 0;
  std::size_t target_vertices = 0;  ///< the count this pass aimed at (kTargetLength)
  std::size_t vertex_budget = 0;    ///< the run's budget (budget_factor x input, capped)
  std::size_t vertices_after = 0, faces_after = 0;
  double seconds = 0.0;  ///< wall time of the pass

  bool changed() const { return !splits.empty() || !collapses.empty() || !flips.empty(); }
};

/// Throws ConfigError when an option is outside its valid range.
void validate(const RemeshOptions& options);

/// One remesh pass on `base` (M), with decisions from the stylized positions
/// `stylized_positions` ([n,3] float32, rows in to_tensors(base) order: M^S
/// shares M's topology). Operations are applied one at a time, each checked
/// topologically (OpenMesh) and geometrically on M (no flipped normals, no
/// zero-area face, no edge above the local limit after a collapse, no
/// boundary-to-interior collapse). Deleted elements are garbage-collected, so
/// handles change; ids stay with their vertices. Throws InputError (shape,
/// dtype, row count), NonFiniteError (NaN in either mesh) or ConfigError; an
/// empty mesh or an empty selection gives a report with no operation.
/// `input_vertices` and `input_edges` are the counts of the run's input (the
/// budget's base; 0 = the current mesh's).
/// `creases`: the run's crease edges (find_creases of its input, carried
/// over); nullptr finds those of `base` (a static pass).
/// `spacing`: the run input's (input_spacing, carried over), for
/// input-relative targets; nullptr gives absolute ones (a static pass).
/// `reading`: the optimization's per-row activity and persistence (RemeshState), or nullptr.
RemeshReport remesh(Mesh& base, const at::Tensor& stylized_positions, const RemeshOptions& options = {},
                    std::size_t input_vertices = 0, std::size_t input_edges = 0, const CreaseEdges* creases = nullptr,
                    const InputSpacing* spacing = nullptr, const SurfaceReading* reading = nullptr);

/// The run's vertex budget: budget_factor x input_vertices, capped by
/// max_vertices and, where input_edges > 0, by budget_factor / 4 x
/// (input_vertices + input_edges), the count of the input's 1:4
/// subdivision: an open mesh reaches that well below 4 V, and a factor up
/// to 4 never spends more than uniform refinement would.
std::size_t vertex_budget(std::size_t input_vertices, const RemeshOptions& options, std::size_t input_edges = 0);

/// The count the next kTargetLength pass aims at: the current count grown by
/// growth_per_pass, capped by the budget (never below the current count's
/// share of it).
std::size_t pass_target_vertices(std::size_t current_vertices, std::size_t input_vertices,
                                 const RemeshOptions& options, std::size_t input_edges = 0);

/// Carries creases across a pass: a split crease becomes its two halves.
void carry_over(CreaseEdges& creases, const RemeshReport& report);

/// Carries per-vertex target lengths across a pass: each split vertex gets the
/// mean of its parents' targets (when both have one). Collapsed ids simply
/// stop matching; survivors keep theirs.
void carry_over(TargetLengths& targets, const RemeshReport& report);

/// Carries the input's spacing across a pass, the same way.
void carry_over(InputSpacing& spacing, const RemeshReport& report);

}  // namespace r3m
