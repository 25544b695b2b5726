#pragma once
/// The CLIP guidance model as the rest of the engine uses it: a tokenizer, a
/// frozen model, and a per-prompt cache of text embeddings.
#include <ATen/core/Tensor.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "r3m/clip/model.h"
#include "r3m/clip/tokenizer.h"

namespace r3m::clip {

/// Tokenizer + model. Copies share state; all methods are thread-safe.
class Clip {
 public:
  /// Loads weights (any supported format) and the BPE vocabulary.
  static Clip load(const std::filesystem::path& weights, const std::filesystem::path& vocab,
                   const ClipOptions& options = {});

  Clip(Tokenizer tokenizer, ClipModel model);

  /// Token ids [B, context_length] int64, zero padded; `truncated` (if given)
  /// receives one flag per prompt that was cut to fit.
  at::Tensor tokenize(const std::vector<std::string>& prompts, std::vector<bool>* truncated = nullptr) const;

  /// encode_text of one prompt, [embed_dim] float32, computed once per prompt.
  at::Tensor text_embedding(const std::string& prompt) const;

  /// Embeddings of renders [B,3,H,W] float32 in [0,1] -> [B, embed_dim]
  /// float32 (resized and normalized here); differentiable w.r.t. renders.
  at::Tensor encode_renders(const at::Tensor& renders) const;

  /// Embedding of an image prompt file (reference preprocessing), [embed_dim] float32.
  at::Tensor image_file_embedding(const std::filesystem::path& path) const;

  const Tokenizer& tokenizer() const;
  const ClipModel& model() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
};

}  // namespace r3m::clip
