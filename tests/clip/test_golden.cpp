// Golden parity with the reference implementation on the tiny model: text
// and image embeddings, logit scale and the inferred sizes.
#include <gtest/gtest.h>

#include <c10/core/GradMode.h>

#include "clip_test_util.h"
#include "r3m/clip/preprocess.h"

namespace r3m::clip {
namespace {

using test::golden;

const Clip& tiny_clip() {
  static const Clip clip = Clip::load(test::tiny_weights(), test::vocab_path());
  return clip;
}

TEST(ClipGolden, SizesAreInferredFromWeights) {
  const ClipHParams& h = tiny_clip().model().hparams();
  const auto& c = golden()["config"];
  EXPECT_EQ(h.text_width, c["text_width"].get<int64_t>());
  EXPECT_EQ(h.text_layers, c["text_layers"].get<int64_t>());
  EXPECT_EQ(h.vision_width, c["vision_width"].get<int64_t>());
  EXPECT_EQ(h.vision_layers, c["vision_layers"].get<int64_t>());
  EXPECT_EQ(h.vision_patch_size, c["patch"].get<int64_t>());
  EXPECT_EQ(h.image_resolution, c["res"].get<int64_t>());
  EXPECT_EQ(h.embed_dim, c["embed"].get<int64_t>());
  EXPECT_EQ(h.context_length, 77);
  EXPECT_EQ(h.vocab_size, 49408);
  EXPECT_EQ(h.text_heads, 2);
  EXPECT_EQ(h.vision_heads, 2);
}

TEST(ClipGolden, LogitScaleMatches) {
  EXPECT_NEAR(tiny_clip().model().logit_scale(), golden()["logit_scale"].get<double>(), 1e-5);
}

TEST(ClipGolden, TextEmbeddingsMatchReference) {
  c10::AutoGradMode no_grad(false);
  std::vector<std::string> prompts;
  for (const auto& e : golden()["text"]) prompts.push_back(e["prompt"].get<std::string>());
  const at::Tensor batch = tiny_clip().model().encode_text(tiny_clip().tokenize(prompts));
  ASSERT_EQ(batch.size(0), static_cast<int64_t>(prompts.size()));
  for (size_t i = 0; i < prompts.size(); ++i) {
    const at::Tensor want = test::json_vector(golden()["text"][i]["embedding"]);
    EXPECT_GE(test::cosine(batch[i], want), 0.9999) << prompts[i];
    EXPECT_LE(test::relative_l2(batch[i], want), 1e-3) << prompts[i];
  }
}

TEST(ClipGolden, CachedTextEmbeddingEqualsBatchedOne) {
  const auto& entry = golden()["text"][2];
  const std::string prompt = entry["prompt"].get<std::string>();
  const at::Tensor first = tiny_clip().text_embedding(prompt);
  const at::Tensor second = tiny_clip().text_embedding(prompt);
  EXPECT_EQ(first.data_ptr(), second.data_ptr());  // served from the cache
  EXPECT_FALSE(first.requires_grad());
  EXPECT_LE(test::relative_l2(first, test::json_vector(entry["embedding"])), 1e-3);
}

TEST(ClipGolden, ImageEmbeddingsMatchReference) {
  for (const auto& entry : golden()["image"]) {
    const std::string file = entry["file"].get<std::string>();
    const at::Tensor got = tiny_clip().image_file_embedding(test::data_dir() / file);
    const at::Tensor want = test::json_vector(entry["embedding"]);
    EXPECT_GE(test::cosine(got, want), 0.9999) << file;
    EXPECT_LE(test::relative_l2(got, want), 1e-3) << file;
  }
}

TEST(ClipGolden, Bfloat16StaysCloseToFloat32) {
  const Clip bf16 = Clip::load(test::tiny_weights(), test::vocab_path(), {Precision::BFloat16});
  for (const auto& entry : golden()["image"]) {
    const std::string file = entry["file"].get<std::string>();
    const at::Tensor got = bf16.image_file_embedding(test::data_dir() / file);
    EXPECT_GE(test::cosine(got, test::json_vector(entry["embedding"])), 0.99) << file;
  }
  const auto& text = golden()["text"][0];
  EXPECT_GE(test::cosine(bf16.text_embedding(text["prompt"].get<std::string>()), test::json_vector(text["embedding"])),
            0.99);
}

}  // namespace
}  // namespace r3m::clip
