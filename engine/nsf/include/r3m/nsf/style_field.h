#pragma once
/// The neural style field (paper 3.1, Text2Mesh): a coordinate network from
/// normalized vertex positions to per-vertex color and 3D displacement.
/// It has no parameter that depends on the vertex count, so it can be queried
/// at new vertices after every remesh.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "r3m/core/precision.h"

namespace r3m {

/// A mirror plane of the style field: the coordinate plane through the origin
/// (the center of the unit box the positions live in) normal to this axis.
enum class Symmetry { kNone = 0, kX = 1, kY = 2, kZ = 3 };  // axis index + 1

struct NsfOptions {
  double sigma = 5.0;              ///< std of the Fourier matrix B entries (Text2Mesh default)
  int64_t fourier_features = 256;  ///< columns of B; input width is 3 + 2 * this
  int64_t width = 256;             ///< hidden width of every layer
  int64_t base_layers = 4;         ///< 256x256 layers after the first (input) layer
  int64_t head_layers = 2;         ///< hidden layers per head before its output layer
  bool progressive_encoding = true;  ///< enable frequency i from iteration ~ i * 2 * features / iterations
  double max_displacement = 0.1;   ///< bound on |d| (paper), applied smoothly: max * tanh(|d| / max)
  uint64_t seed = 0;               ///< seeds B and the initial weights
  /// Mirror symmetry (Text2Mesh's --symmetry, any axis): colors are even and
  /// displacements mirror-equivariant across the plane, exactly, for any
  /// weights. Costs a second query of every point (its mirror image).
  Symmetry symmetry = Symmetry::kNone;
  /// Matmuls and activations in bf16 (weights cast per call from the fp32
  /// masters, so gradients and Adam state stay fp32); the encoding and the
  /// output heads' tanh/bound stay fp32. Auto resolves as effective_precision.
  Precision precision = Precision::Float32;
};

/// Outputs for n query points.
struct StyleSample {
  at::Tensor colors;         ///< [n,3] float32 in (0,1): 0.5 + tanh(c)/2
  at::Tensor displacements;  ///< [n,3] float32 with L2 norm <= max_displacement
};

class NeuralStyleField {
 public:
  /// Throws ConfigError for non-positive sizes or sigma.
  explicit NeuralStyleField(const NsfOptions& options = {});
  ~NeuralStyleField();
  NeuralStyleField(NeuralStyleField&&) noexcept;
  NeuralStyleField& operator=(NeuralStyleField&&) noexcept;

  /// positions: [n,3] float32 in the unit box. `iteration` (0-based) and
  /// `total_iterations` drive the progressive encoding; they are explicit so
  /// forward() has no hidden state. Output heads start at zero, so iteration 0
  /// gives colors 0.5 and zero displacement (the input mesh).
  StyleSample forward(const at::Tensor& positions, int64_t iteration, int64_t total_iterations) const;

  /// forward() in two halves: decode(encode(p, i, n)) is forward(p, i, n).
  /// encode() is the Fourier input of the MLP (under symmetry, of p and its
  /// mirror image), in the compute precision; it needs no gradient. Once
  /// encoding_settled(i, n) (every frequency on), it no longer depends on
  /// the iteration, so a caller that queries the same points again may keep
  /// it (the session does, until the base mesh changes).
  at::Tensor encode(const at::Tensor& positions, int64_t iteration, int64_t total_iterations) const;
  StyleSample decode(const at::Tensor& encoded) const;
  bool encoding_settled(int64_t iteration, int64_t total_iterations) const;

  /// The trainable tensors (B is a fixed buffer, not among them).
  std::vector<at::Tensor> parameters() const;

  /// Named state (parameters and the B buffer) for checkpoints.
  std::vector<std::pair<std::string, at::Tensor>> named_state() const;

  const NsfOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Per-frequency weights of the progressive encoding at `iteration`:
/// [fourier_features] float32 in [0,1]; alpha_i = clamp((t - tau i) / tau, 0, 1),
/// tau = 2 * features / total_iterations (Text2Mesh's ProgressiveEncoding).
at::Tensor progressive_weights(int64_t features, int64_t iteration, int64_t total_iterations);

/// Smoothly bounds the L2 norm of each row of d ([n,3]) by `max_norm`;
/// the identity to first order near zero, so gradients live at d = 0.
at::Tensor bound_norm(const at::Tensor& d, double max_norm);

}  // namespace r3m
