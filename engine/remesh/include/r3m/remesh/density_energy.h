#pragma once
/// The adaptive density energy E_a (paper Eq. 9, 10, 15) as a differentiable
/// libtorch function of the stylized vertex positions.
#include <ATen/core/Tensor.h>

#include "r3m/mesh/mesh.h"
#include "r3m/remesh/density.h"

namespace r3m {

/// Default weight w_E of E_a in the total loss. The paper's 150 multiplies
/// (1/n')||l - l'||, which shrinks like 1/sqrt(n) times the edge length; on
/// the relative, count-independent form below the same pull at the paper's
/// mesh sizes is far smaller (docs/method.md gives the measured choice).
inline constexpr float kDefaultDensityWeight = 0.1f;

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

/// weight * E_a with E_a = (1/sqrt(n')) || (l(M^S) - l'(M')) / l'(M') ||_2 over
/// the matched rows: Eq. 15's norm of relative errors, i.e. their root mean
/// square, so that it neither shrinks with the vertex count nor depends on
/// the mesh's scale (n' = number of matched rows). Returns a 0-dim tensor of
/// `positions`' dtype, differentiable in `positions`; with no matched row it
/// is 0 and its gradient is zero (an empty selection is not an error).
/// With `paper_norm`, Eq. 15 as printed instead: (1/n') || l(M^S) - l'(M') ||_2,
/// absolute lengths, whose weight the paper gives as w_E = 150.
at::Tensor adaptive_density_energy(const at::Tensor& positions, const at::Tensor& edges,
                                   const MatchedTargets& matched, float weight = kDefaultDensityWeight,
                                   bool paper_norm = false);

/// `positions` unchanged in value, but its gradient keeps only the part
/// tangent to the surface: g - (g . n) n per row, `normals` [n,3] unit
/// (detached). The paper's density energy pulls vertices along the surface;
/// through this it cannot push them off it.
at::Tensor tangential_only(const at::Tensor& positions, const at::Tensor& normals);

}  // namespace r3m
