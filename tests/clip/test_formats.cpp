// The three weight formats made from the same fixture load to identical
// models; the OrderedDict state dict that libtorch 1.13 rejects loads too.
#include <gtest/gtest.h>

#include <c10/core/GradMode.h>

#include "clip_test_util.h"
#include "format_writers.h"
#include "r3m/clip/preprocess.h"

namespace r3m::clip {
namespace {

struct Outputs {
  at::Tensor text, image;
};

Outputs run(const ClipModel& model) {
  c10::AutoGradMode no_grad(false);
  const Clip clip(test::shared_tokenizer(), model);
  const at::Tensor tokens = clip.tokenize({"a horse made of wood", "brick"});
  const at::Tensor image = load_image_prompt(test::data_dir() / "tiny-clip.img2.png", model.hparams().image_resolution);
  return {model.encode_text(tokens), model.encode_image(image)};
}

const StateDict& reference_weights() {
  static const StateDict w = read_torch_save(test::tiny_weights());
  return w;
}

const Outputs& reference_outputs() {
  static const Outputs o = run(ClipModel::from_state_dict(reference_weights()));
  return o;
}

void expect_identical(const LoadedWeights& loaded) {
  const Outputs got = run(ClipModel::from_state_dict(loaded.tensors));
  EXPECT_TRUE(at::equal(got.text, reference_outputs().text)) << format_name(loaded.format);
  EXPECT_TRUE(at::equal(got.image, reference_outputs().image)) << format_name(loaded.format);
}

TEST(ClipFormats, SharedFixtureIsAPlainDictStateDict) {
  const LoadedWeights w = load_weights(test::tiny_weights());
  EXPECT_EQ(w.format, WeightFormat::TorchSave);
  EXPECT_EQ(w.tensors.size(), 62u);
  EXPECT_EQ(w.tensors.at("text_projection").scalar_type(), at::kHalf);  // stored as fp16 in the fixture
}

TEST(ClipFormats, OrderedDictStateDictLoadsIdentically) {
  test::TempDir dir;
  const auto path = dir / "tiny-ordered.pt";
  test::write_ordered_dict_copy(test::tiny_weights(), path);
  const LoadedWeights w = load_weights(path);
  EXPECT_EQ(w.format, WeightFormat::TorchSave);
  EXPECT_EQ(w.tensors.size(), reference_weights().size());
  expect_identical(w);
}

TEST(ClipFormats, TorchScriptArchiveLoadsIdentically) {
  test::TempDir dir;
  const auto path = dir / "tiny-jit.pt";
  test::write_torchscript(reference_weights(), path);
  const LoadedWeights w = load_weights(path);
  EXPECT_EQ(w.format, WeightFormat::TorchScript);
  expect_identical(w);
}

TEST(ClipFormats, Fp16TorchScriptLikeOpenAiReleaseLoads) {
  StateDict half;
  for (const auto& [name, t] : reference_weights()) half[name] = t.to(at::kHalf);
  test::TempDir dir;
  const auto path = dir / "tiny-jit-fp16.pt";
  test::write_torchscript(half, path);
  const Outputs got = run(ClipModel::from_state_dict(load_weights(path).tensors));
  EXPECT_GE(test::cosine(got.image, reference_outputs().image), 0.999);
  EXPECT_GE(test::cosine(got.text, reference_outputs().text), 0.999);
}

TEST(ClipFormats, HuggingFaceSafetensorsLoadIdentically) {
  test::TempDir dir;
  const auto path = dir / "model.safetensors";
  test::write_hf_safetensors(reference_weights(), path);
  const StateDict raw = read_safetensors(path);
  EXPECT_TRUE(raw.count("vision_model.encoder.layers.0.self_attn.q_proj.weight"));
  const LoadedWeights w = load_weights(path);
  EXPECT_EQ(w.format, WeightFormat::Safetensors);
  expect_identical(w);
}

TEST(ClipFormats, OpenAiNamedSafetensorsLoadIdentically) {
  test::TempDir dir;
  const auto path = dir / "openai.safetensors";
  StateDict with_extra = reference_weights();
  with_extra["input_resolution"] = at::tensor({64}, at::kLong);  // unknown keys are ignored
  test::write_safetensors(with_extra, path);
  expect_identical(load_weights(path));
}

TEST(ClipFormats, ParametersNeverRequireGrad) {
  const ClipModel model = ClipModel::from_state_dict(reference_weights());
  const at::Tensor image = at::rand({1, 3, 64, 64}).requires_grad_(true);
  const at::Tensor out = model.encode_image(image);
  ASSERT_TRUE(out.requires_grad());
  out.sum().backward();
  ASSERT_TRUE(image.grad().defined());
  // Text output depends on weights only: with frozen weights it needs no graph.
  const Clip clip(test::shared_tokenizer(), model);
  EXPECT_FALSE(model.encode_text(clip.tokenize({"x"})).requires_grad());
}

}  // namespace
}  // namespace r3m::clip
