#pragma once
/// The adaptive density energy E_a (paper Eq. 9, 10, 15) as a differentiable
/// libtorch function of the stylized vertex positions.
#include <ATen/core/Tensor.h>

#include "r3m/mesh/mesh.h"
#include "r3m/remesh/density.h"

namespace r3m {

/// Paper's weight w_E of E_a in the total loss.
inline constexpr float kDefaultDensityWeight = 150.f;

/// Unique undirected edges of `mesh` as row pairs: [E,2] int64 indices into
/// to_tensors(mesh) rows (deleted elements skipped).
at::Tensor edge_rows(const Mesh& mesh);

/// l(M^S) of Eq. 10: [n] mean one-ring edge length of each vertex, differentiable
/// in `positions` ([n,3] float32 or float64). `edges` is [E,2] int64 (edge_rows).
/// A vertex without edges gets 0. Throws InputError naming the bad tensor.
at::Tensor one_ring_mean_length(const at::Tensor& positions, const at::Tensor& edges);

/// The prior's targets matched to the rows of a mesh by id ("the vertex ids
/// present in both M' and M^S"). Recompute after every topology change.
struct MatchedTargets {
  at::Tensor rows;     ///< [k] int64 rows of the current mesh whose id the prior has
  at::Tensor targets;  ///< [k] float32 l'_p of those rows
};

/// Matches `prior` to `ids` ([n] int64, to_tensors(mesh).ids). Ids only one side has are skipped.
MatchedTargets match_targets(const at::Tensor& ids, const TargetLengths& prior);

/// weight * E_a with E_a = (1/n') || l(M^S) - l'(M') ||_2 over the matched rows
/// (Eq. 15, n' = number of matched rows). Returns a 0-dim tensor of `positions`'
/// dtype, differentiable in `positions`; with no matched row it is 0 and its
/// gradient is zero (an empty selection is not an error).
at::Tensor adaptive_density_energy(const at::Tensor& positions, const at::Tensor& edges,
                                   const MatchedTargets& matched, float weight = kDefaultDensityWeight);

}  // namespace r3m
