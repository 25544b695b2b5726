#pragma once
/// CLIP's vision and text transformers (OpenAI model.py: pre-LayerNorm
/// residual blocks, QuickGELU, causal text mask, end-of-text pooling, class
/// token + ln_post + proj). Every size is inferred from the weights. The
/// model is frozen: its tensors never require grad, so autograd reaches only
/// the inputs (rendered images).
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <memory>

#include "r3m/clip/weights.h"
#include "r3m/core/precision.h"

namespace r3m::clip {

/// Arithmetic of both towers: fp32, or bf16 weights, matmuls, softmax and
/// MLP activations with LayerNorm, residuals and outputs in fp32 (~2-3x
/// faster on avx512_bf16); Auto picks bf16 where the CPU runs it natively.
using Precision = r3m::Precision;

/// Options of a loaded model.
struct ClipOptions {
  Precision precision = Precision::Float32;  ///< default fp32; options() reports Auto resolved
};

/// Sizes of a CLIP ViT model, as the reference infers them from a state dict.
struct ClipHParams {
  int64_t embed_dim = 0;          ///< joint embedding width (text_projection columns)
  int64_t image_resolution = 0;   ///< input side in pixels (patch * grid)
  int64_t vision_width = 0;       ///< vision transformer width (conv1 out channels)
  int64_t vision_layers = 0;      ///< vision residual blocks
  int64_t vision_patch_size = 0;  ///< conv1 kernel size
  int64_t vision_heads = 0;       ///< vision_width / 64
  int64_t context_length = 0;     ///< text positional embedding rows (77)
  int64_t vocab_size = 0;         ///< token embedding rows (49408)
  int64_t text_width = 0;         ///< text transformer width
  int64_t text_layers = 0;        ///< text residual blocks
  int64_t text_heads = 0;         ///< text_width / 64
};

/// Infers the sizes; throws ModelError for ResNet checkpoints, missing keys,
/// or inconsistent shapes (naming the tensor).
ClipHParams infer_hparams(const StateDict& weights);

/// A frozen CLIP model. Copies share the weights; const methods are thread-safe.
class ClipModel {
 public:
  /// Checks every tensor's presence and shape against the inferred sizes and
  /// converts them once to the compute dtype. Extra keys are ignored.
  static ClipModel from_state_dict(const StateDict& weights, const ClipOptions& options = {});

  /// Text tokens [B, context_length] int64 (zero padded) -> [B, embed_dim] float32.
  at::Tensor encode_text(const at::Tensor& tokens) const;

  /// CLIP-normalized images [B, 3, R, R] float32 (R = image_resolution)
  /// -> [B, embed_dim] float32, differentiable with respect to the images.
  at::Tensor encode_image(const at::Tensor& images) const;

  /// The logit multiplier exp(logit_scale) (the reference's model.logit_scale.exp()).
  double logit_scale() const;

  const ClipHParams& hparams() const;
  const ClipOptions& options() const;

 private:
  struct Impl;
  explicit ClipModel(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
};

}  // namespace r3m::clip
