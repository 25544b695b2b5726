#pragma once
/// The edge-length target field of adaptive remeshing: how long an edge of
/// the stylized mesh M^S should be around each vertex so that a vertex
/// budget is spent where the surface bends. On curvature kappa an edge of
/// length h deviates from the surface by about kappa h^2 / 8 in position and
/// kappa h / 2 in normal. Minimizing the area-integrated normal error at a
/// fixed vertex count (sum A / h^2) gives h = c / kappa^(1/3); equalizing it
/// instead would give kappa^(-1), equalizing the position error kappa^(-1/2).
#include <ATen/core/Tensor.h>

#include <cstddef>
#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// How the sizing field is built.
struct SizingOptions {
  /// Curvature floor as a fraction of the mean curvature (default 0.1): flat
  /// regions still get edges at most (1/0.1)^(1/3) = 2.2x the length of
  /// average ones, so a budget never starves them.
  float curvature_floor = 0.1f;
  /// h = c / (kappa + floor)^exponent (default 1/3, in [0, 2]): 1/3 spends
  /// vertices to minimize the mean normal error (what shading and normal
  /// consistency see); larger is more adaptive, 0 uniform. Measured on the
  /// issue-11 ablation against 1/2 (docs/method.md).
  float exponent = 1.f / 3.f;
  /// Neighbour-averaging half steps over the curvature (default 2): a single
  /// edge's normal change is noisy on a coarse mesh.
  int smoothing_sweeps = 2;
  /// Shortest target, as a fraction of the largest bounding-box side
  /// (default 0.004: below it the NSF's Fourier features resolve no detail).
  float min_length = 0.004f;
  /// Edges also get a target from their own bend (default false): the angle
  /// between their two faces' normals over the distance of the faces'
  /// centroids (1/R on a sampled sphere). Vertex normals average a cube's
  /// corner over its faces, so without it a cube's flat face diagonals and
  /// its bent edges get the same target. Splits then sit on bends, but the
  /// even ablation was worse on all five meshes (docs/method.md, deviation 20).
  bool edge_bends = false;
  /// Targets relative to the run's input (default false; needs an
  /// InputSpacing, so a static pass stays absolute): h_p = c L_p ((kappa_p +
  /// floor) / (kappa_base_p + floor_base))^(-exponent), L_p the input's
  /// spacing and kappa_base the base mesh's own curvature. Where the stylized
  /// surface bends as the base does, this refines like the 1:4 subdivision
  /// (which keeps the input's spacing), and vertices go where the
  /// stylization bends more than the input. Not the default: worse in
  /// Chamfer on some inputs (docs/method.md, deviation 22).
  bool input_relative = false;
  /// Normal-error tolerance in degrees (default 0 = off, in [0, 90]):
  /// h_p = tolerance / (kappa_p x activity factor), the length over which
  /// the stylized normal turns by the tolerance, with no scale solved for a
  /// vertex count, so the surface alone decides the count. Measured on the
  /// developing-detail protocol at 10 degrees: every added vertex on the
  /// bumps, but the plain half left at its input's 8 degrees per edge cost
  /// more than the bumps gained (docs/method.md deviation 24).
  float tolerance_degrees = 0.f;
  /// Where the optimization keeps pushing: targets shrink by the vertex's
  /// relative activity (read_surface in remesh_state.h, clamped to
  /// [1/activity_max, activity_max]) to this power (default 1/2, in [0, 2];
  /// 0 = curvature only). Curvature cannot see detail the style field has
  /// not drawn yet; the loss's residual can (docs/method.md deviation 24).
  float activity_exponent = 0.5f;
  /// Clamp of the relative activity (default 4, in [1, 100]).
  float activity_max = 4.f;
  /// A vertex whose persistence is below this is settled (default 0.5, in
  /// [0, 1]; 0 = never): no split starts from it, and a collapse may remove
  /// it when the run added it. Zero-mean noise of the moments' decay reads about 0.23 and a steady
  /// push 1, so 0.5 splits only where the loss keeps pushing one way, which
  /// is what decides when a region has enough vertices (docs/method.md 24).
  float persistence_min = 0.5f;
  /// Weight of the past in the activity's running moments per iteration
  /// (default 0.9, in [0, 1): about ten iterations, one remesh interval).
  float activity_decay = 0.9f;
};

/// What the optimization says about each vertex of the mesh (one entry per
/// row; either vector may be empty): where the loss pushes, and how
/// steadily (remesh_state.h computes both from the loss's gradient).
struct SurfaceReading {
  std::vector<float> activity;     ///< relative residual (mean 1): targets shrink where it is high
  std::vector<float> persistence;  ///< |mean gradient| / RMS gradient in [0, 1]: ~0.2 for noise, 1 for a steady push
  /// Ids below this are the run input's: a run's collapses never remove them
  /// (0 = no vertex is protected), so the input's resolution is a floor.
  VertexId first_added_id = 0;
};

/// The run input's local spacing, keyed by vertex id: the mean distance to
/// the one-ring neighbours; a split vertex gets its parents' mean
/// (carry_over in remesh.h).
struct InputSpacing {
  std::vector<VertexId> ids;
  std::vector<float> lengths;  ///< same order as ids
};

/// The spacing of `input` at its own positions.
InputSpacing input_spacing(const Mesh& input);

/// Per-vertex sizing field, one entry per live vertex in to_tensors(mesh) row order.
struct SizingField {
  std::vector<VertexId> ids;         ///< stable vertex ids
  std::vector<float> curvature;      ///< kappa_p: normal change per unit length along the edges, smoothed
  std::vector<float> target_length;  ///< h_p, clamped below by min_length
  std::vector<char> settled;         ///< the reading's persistence below persistence_min (empty: none read)
  std::size_t target_vertices = 0;   ///< the vertex count c was solved for
  /// Of the absolute rule h(kappa) = max(min_length, c / (kappa + floor)^exponent)
  /// at this count (also when target_length is input-relative).
  double c = 0, floor = 0, exponent = 1.0 / 3.0, min_length = 0;

  /// The absolute rule's h(kappa), for a curvature measured elsewhere (an edge's bend).
  double target_for(double kappa) const;
};

/// The sizing field of `mesh`'s topology at `positions` ([n,3] float32 rows
/// in to_tensors order; the stylized M^S), scaled so that an isotropic mesh
/// following it has about `target_vertices` vertices. Input-relative when
/// options.input_relative and `spacing` is given (a vertex missing from it
/// counts as the spacing's mean). `reading`: the optimization's activity and
/// persistence per row (RemeshState), or nullptr for curvature alone. Throws
/// InputError / NonFiniteError for bad positions, ConfigError for bad
/// options. An empty mesh gives an empty field.
SizingField compute_sizing(const Mesh& mesh, const at::Tensor& positions, std::size_t target_vertices,
                           const SizingOptions& options = {}, const InputSpacing* spacing = nullptr,
                           const SurfaceReading* reading = nullptr);

/// Throws ConfigError when an option is outside its valid range.
void validate(const SizingOptions& options);

}  // namespace r3m
