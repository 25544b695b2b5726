#pragma once
/// What a run's remesher carries from pass to pass: the input's counts (the
/// vertex budget's base), its creases and spacing, the density prior M' of
/// Eq. 13, and where the optimization keeps pushing the stylized surface
/// (the sizing field's activity). A Session holds one; a static pass needs none.
#include <ATen/core/Tensor.h>

#include <cstddef>
#include <vector>

#include "r3m/mesh/mesh.h"
#include "r3m/remesh/density.h"
#include "r3m/remesh/remesh.h"
#include "r3m/remesh/sizing.h"

namespace r3m {

/// Running moments of the loss gradient with respect to each stylized vertex
/// (Adam's first and second moments, per vertex), rows in the order of `ids`.
struct SurfacePush {
  at::Tensor ids;     ///< [n] int64 vertex ids; undefined before the first observation
  at::Tensor first;   ///< [n,3] float32: exponential mean of the gradient
  at::Tensor second;  ///< [n] float32: exponential mean of its squared norm
};

/// The reading of `push` on `mesh` at `positions` ([n,3], to_tensors order),
/// one entry per row, each smoothed by `sweeps` half steps over the one-ring:
/// - activity: each vertex's RMS gradient over the square root of its area
///   (one third of its faces'), relative to the area-weighted mean. The
///   gradient a shaded or CLIP loss puts on a vertex grows with the residual
///   and with the element size h (pixels ~ h^2, their sensitivity ~ 1/h), so
///   over sqrt(area) it reads the residual alone: refining a region does not
///   raise its own reading.
/// - persistence: |mean gradient| / RMS gradient, Palfinger's relative
///   velocity: near 1 while the loss keeps pushing a vertex one way, about
///   sqrt((1 - decay) / (1 + decay)) for zero-mean noise.
/// Both empty when `push` has no rows or is all zero; a vertex the push has
/// not seen reads 1 and 1 (the mean, and not settled).
SurfaceReading read_surface(const Mesh& mesh, const at::Tensor& positions, const SurfacePush& push, int sweeps);

class RemeshState {
 public:
  /// The state of a run whose input is `input` (the budget's base, its creases and spacing).
  RemeshState(const Mesh& input, float crease_degrees);

  /// One pass on `base` (see remesh()) with the run's state, which it then
  /// carries over the pass: creases, spacing, prior targets and push. With
  /// kTargetLength, a pass after observations that were all zero (the loss
  /// pushes nowhere) splits nothing.
  RemeshReport pass(Mesh& base, const at::Tensor& stylized, const RemeshOptions& options);

  /// Adds one iteration's gradient of the loss with respect to the stylized
  /// vertices ([n,3], rows as `ids`, [n] int64) to the push, with weight
  /// 1 - decay (decay in [0, 1)). A vertex seen for the first time starts at
  /// its gradient (no zero bias); rows are matched by id, so any order works.
  void observe(const at::Tensor& ids, const at::Tensor& gradient, float decay);

  /// Eq. 13's targets from the prior M' = `base` at `stylized`.
  void refresh_prior(const Mesh& base, const at::Tensor& stylized, const DensityOptions& options);

  std::size_t input_vertices = 0;  ///< of the run's input
  std::size_t input_edges = 0;     ///< of the run's input (0 = no cap: old checkpoints)
  VertexId first_added_id = 0;     ///< the input's next id: vertices from here on were added by the run
  CreaseEdges creases;             ///< the input's, carried over its splits
  InputSpacing spacing;            ///< the input's, carried over its splits (input-relative sizing)
  TargetLengths prior;             ///< Eq. 13 of the prior M', carried over (split vertices: parents' mean)
  bool has_prior = false;
  SurfacePush push;                ///< carried over (split vertices: parents' mean)
};

}  // namespace r3m
