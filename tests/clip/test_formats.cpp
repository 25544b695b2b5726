// The three weight formats made from the same fixture load to identical
// models; the OrderedDict state dict that libtorch 1.13 rejects loads too.
#include <gtest/gtest.h>

#include <c10/core/GradMode.h>
#include <torch/script.h>

#include <set>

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

TEST(ClipFormats, TorchScriptTensorsAreWhatJitListsAsParametersAndBuffers) {
  // A module shaped like OpenAI's: parameters, buffers (input_resolution),
  // non-tensor attributes (training, ints, strings, typed lists and dicts,
  // which libtorch's pickler writes through torch.jit._pickle) and a plain
  // tensor attribute (attn_mask), which the pickle cannot tell from a buffer
  // and which is returned as well (ClipModel ignores names it does not use).
  torch::jit::Module root("__torch__.Clip"), block("__torch__.clip.Block");
  block.register_parameter("weight", at::randn({3, 2}), /*is_buffer=*/false);
  block.register_attribute("attn_mask", c10::TensorType::get(), at::ones({2, 2}));
  block.register_attribute("heads", c10::IntType::get(), 4);
  block.register_attribute("training", c10::BoolType::get(), false);
  block.register_attribute("sizes", c10::ListType::ofInts(), c10::List<int64_t>({2, 3}));
  block.register_attribute("scales", c10::ListType::ofFloats(), c10::List<double>({0.5}));
  block.register_attribute("masks", c10::ListType::ofTensors(), c10::List<at::Tensor>({at::zeros({2})}));
  c10::Dict<std::string, int64_t> ids;
  ids.insert("a", 1);
  block.register_attribute("ids", c10::DictType::create(c10::StringType::get(), c10::IntType::get()), ids);
  root.register_module("block", block);
  root.register_parameter("logit_scale", at::tensor({4.6f}), /*is_buffer=*/false);
  root.register_buffer("input_resolution", at::tensor({224}, at::kLong));
  root.register_attribute("name", c10::StringType::get(), std::string("x"));
  test::TempDir dir;
  const auto path = dir / "shaped.pt";
  root.save(path.string());

  const torch::jit::Module loaded = torch::jit::load(path.string());  // a trusted file, made above
  StateDict jit;
  for (const auto& p : loaded.named_parameters()) jit[p.name] = p.value;
  for (const auto& b : loaded.named_buffers()) jit[b.name] = b.value;
  jit["block.attn_mask"] = loaded.attr("block").toModule().attr("attn_mask").toTensor();
  const StateDict ours = read_torchscript(path);
  ASSERT_EQ(ours.size(), jit.size());
  for (const auto& [name, t] : jit) {
    ASSERT_TRUE(ours.count(name)) << name;
    EXPECT_TRUE(at::equal(ours.at(name), t)) << name;
    EXPECT_FALSE(ours.at(name).requires_grad()) << name;
  }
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
