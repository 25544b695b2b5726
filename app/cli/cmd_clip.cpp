// textr3mesh-cli clip --model W [--vocab V] [--text T]... [--image PNG]...:
// raw CLIP text and image embeddings as one JSON object.
#include <c10/core/GradMode.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_common.h"
#include "r3m/clip/clip.h"
#include "r3m/clip/fetch.h"
#include "r3m/core/errors.h"

namespace r3m::cli {

namespace {

struct ClipArgs {
  std::string model;
  std::string vocab;
  std::vector<std::string> texts;
  std::vector<std::string> images;
  std::string precision = "fp32";
};

std::vector<float> to_vector(const at::Tensor& t) {
  const at::Tensor c = t.to(at::kFloat).contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

nlohmann::json text_entries(const clip::Clip& model, const std::vector<std::string>& prompts) {
  nlohmann::json out = nlohmann::json::array();
  if (prompts.empty()) return out;
  std::vector<bool> truncated;
  const at::Tensor tokens = model.tokenize(prompts, &truncated);
  const at::Tensor embeddings = model.model().encode_text(tokens);
  const int64_t context = model.model().hparams().context_length;
  for (size_t i = 0; i < prompts.size(); ++i) {
    if (truncated[i])
      std::fprintf(stderr, "warning: prompt %zu is longer than %ld tokens and was truncated\n", i + 1,
                   static_cast<long>(context));
    out.push_back({{"prompt", prompts[i]},
                   {"tokens", model.tokenizer().tokenize(prompts[i], context).ids},
                   {"embedding", to_vector(embeddings[static_cast<int64_t>(i)])}});
  }
  return out;
}

nlohmann::json image_entries(const clip::Clip& model, const std::vector<std::string>& files) {
  nlohmann::json out = nlohmann::json::array();
  for (const std::string& file : files)
    out.push_back({{"file", file}, {"embedding", to_vector(model.image_file_embedding(file))}});
  return out;
}

int run_clip(const ClipArgs& args) {
  if (args.texts.empty() && args.images.empty())
    throw ConfigError("nothing to embed; give at least one --text or --image");
  const clip::ClipOptions options{parse_precision(args.precision)};
  const clip::Clip model = clip::Clip::load(args.model, clip::vocab_path(args.vocab), options);
  c10::AutoGradMode no_grad(false);
  const nlohmann::json j = {{"text", text_entries(model, args.texts)},
                            {"image", image_entries(model, args.images)},
                            {"logit_scale", model.model().logit_scale()}};
  print(j.dump() + "\n");
  return 0;
}

}  // namespace

Command add_clip_command(CLI::App& app) {
  auto args = std::make_shared<ClipArgs>();
  CLI::App* sub = app.add_subcommand("clip", "CLIP text and image embeddings as JSON");
  sub->add_option("--model", args->model, "Weights: OpenAI .pt (TorchScript or state dict) or .safetensors")
      ->required();
  sub->add_option("--vocab", args->vocab, "bpe_simple_vocab_16e6.txt.gz (default: the fetch-model cache)");
  sub->add_option("--text", args->texts, "A text prompt (repeatable)");
  sub->add_option("--image", args->images, "A PNG/JPEG image prompt (repeatable)");
  sub->add_option("--precision", args->precision, "Matmul precision (auto: bf16 where the CPU runs it natively)")
      ->check(CLI::IsMember({"auto", "fp32", "bf16"}));
  return {sub, [args] { return run_clip(*args); }};
}

}  // namespace r3m::cli
