#pragma once
/// Adaptive mesh density (paper 3.3 as decided in METHOD-NOTES "Adaptive
/// density"): per-vertex one-ring lengths l_p, the curvature proxy c_p, the
/// normalized complexity K_p and the ratio Kbar/K_p that drives both the
/// target lengths of the density energy and the remesh decisions.
#include <ATen/core/Tensor.h>

#include <vector>

#include "r3m/mesh/mesh.h"

namespace r3m {

/// How the density field is computed.
struct DensityOptions {
  /// Neighbour-averaging sweeps over c_p (default 2): the uniform Laplacian of
  /// a single vertex is noisy; two sweeps spread a feature over two rings,
  /// enough to split a whole bump rather than one spike, without blurring it away.
  int smoothing_sweeps = 2;
  /// Floor of the clamp of Kbar/K in the target lengths (Eq. 13, default 0.25):
  /// the paper's floor 0 never acts, and without a floor targets shrink forever.
  float kappa_min = 0.25f;
  /// c_p from the Laplacian's component along the vertex normal (default true)
  /// instead of its full norm. The full norm also measures tangential
  /// irregularity, which scales like h, not H h^2: an icosphere's uneven
  /// spacing reads as "curved", splits make spacing uneven, and the split
  /// never stops. The normal component keeps the self-limiting H h^2 scaling.
  bool normal_component = true;
};

/// Per-vertex density quantities. Every vector has one entry per live vertex,
/// in to_tensors(mesh) row order.
struct DensityField {
  std::vector<VertexId> ids;        ///< stable vertex ids
  std::vector<float> mean_length;   ///< l_p: mean distance to the one-ring (Eq. 10)
  std::vector<float> curvature;     ///< c_p: smoothed uniform-Laplacian norm (replaces Eq. 11's numerator)
  std::vector<float> complexity;    ///< K_p = c_p / mean(c) (Eq. 11 as decided in METHOD-NOTES)
  std::vector<float> ratio;         ///< Kbar / K_p (Eq. 14 over Eq. 11); +inf where c_p = 0
  float mean_complexity = 1.f;      ///< Kbar (Eq. 14); 1 by construction unless the mesh is empty
  float mean_of_mean_lengths = 0.f; ///< l_m (Eq. 12)
};

/// Density field of `mesh`'s topology with vertex positions `positions`
/// ([n,3] float32, rows in to_tensors(mesh) order; the stylized M^S or the
/// prior M'). Throws InputError on a wrong shape or dtype, NonFiniteError on
/// NaN/inf rows, ConfigError on bad options. An empty mesh gives an empty field.
DensityField compute_density(const Mesh& mesh, const at::Tensor& positions, const DensityOptions& options = {});

/// Target one-ring lengths l'(M') keyed by vertex id (Eq. 13).
struct TargetLengths {
  std::vector<VertexId> ids;   ///< ids of the prior mesh's vertices
  std::vector<float> lengths;  ///< l'_p = l(M')_p * clamp(Kbar/K_p, kappa_min, 1), same order as ids
};

/// Eq. 13 over a density field of the prior mesh M'.
TargetLengths target_lengths(const DensityField& prior, float kappa_min);

/// Throws ConfigError when an option is outside its valid range.
void validate(const DensityOptions& options);

}  // namespace r3m
