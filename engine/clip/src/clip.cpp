// Clip facade: tokenization into padded tensors and the text-embedding cache.
#include "r3m/clip/clip.h"

#include <ATen/ATen.h>
#include <c10/core/GradMode.h>

#include <map>
#include <mutex>

#include "r3m/clip/preprocess.h"

namespace r3m::clip {

struct Clip::State {
  State(Tokenizer t, ClipModel m) : tokenizer(std::move(t)), model(std::move(m)) {}
  Tokenizer tokenizer;
  ClipModel model;
  std::mutex mutex;
  std::map<std::string, at::Tensor> text_cache;  // prompt -> [embed_dim]
};

Clip::Clip(Tokenizer tokenizer, ClipModel model)
    : state_(std::make_shared<State>(std::move(tokenizer), std::move(model))) {}

Clip Clip::load(const std::filesystem::path& weights, const std::filesystem::path& vocab, const ClipOptions& options) {
  Tokenizer tokenizer = Tokenizer::load(vocab);
  ClipModel model = ClipModel::from_state_dict(load_weights(weights).tensors, options);
  return Clip(std::move(tokenizer), std::move(model));
}

at::Tensor Clip::tokenize(const std::vector<std::string>& prompts, std::vector<bool>* truncated) const {
  const int64_t context = state_->model.hparams().context_length;
  at::Tensor tokens = at::zeros({static_cast<int64_t>(prompts.size()), context}, at::kLong);
  auto acc = tokens.accessor<int64_t, 2>();
  if (truncated) truncated->assign(prompts.size(), false);
  for (size_t i = 0; i < prompts.size(); ++i) {
    const TokenizedText t = state_->tokenizer.tokenize(prompts[i], context);
    for (size_t j = 0; j < t.ids.size(); ++j) acc[static_cast<int64_t>(i)][static_cast<int64_t>(j)] = t.ids[j];
    if (truncated) (*truncated)[i] = t.truncated;
  }
  return tokens;
}

at::Tensor Clip::text_embedding(const std::string& prompt) const {
  {
    std::lock_guard<std::mutex> lock(state_->mutex);
    const auto it = state_->text_cache.find(prompt);
    if (it != state_->text_cache.end()) return it->second;
  }
  // Text embeddings are targets, never differentiated.
  c10::AutoGradMode no_grad(false);
  const at::Tensor embedding = state_->model.encode_text(tokenize({prompt}))[0].contiguous();
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->text_cache.emplace(prompt, embedding).first->second;
}

at::Tensor Clip::encode_renders(const at::Tensor& renders) const {
  return state_->model.encode_image(prepare_renders(renders, state_->model.hparams().image_resolution));
}

at::Tensor Clip::image_file_embedding(const std::filesystem::path& path) const {
  c10::AutoGradMode no_grad(false);
  return state_->model.encode_image(load_image_prompt(path, state_->model.hparams().image_resolution))[0].contiguous();
}

const Tokenizer& Clip::tokenizer() const { return state_->tokenizer; }
const ClipModel& Clip::model() const { return state_->model; }

}  // namespace r3m::clip
