// Size inference on the shapes of OpenAI's released ViT models (tensors are
// zero-strided views, so no model-sized memory is allocated).
#include <gtest/gtest.h>

#include <ATen/ATen.h>

#include "r3m/clip/model.h"
#include "r3m/core/errors.h"

namespace r3m::clip {
namespace {

struct Released {
  const char* name;
  int64_t vision_width, vision_layers, patch, grid, embed, text_width, text_layers;
};

at::Tensor shaped(std::vector<int64_t> sizes) { return at::zeros({1}).expand(sizes); }

StateDict shapes_of(const Released& m) {
  StateDict w;
  w["visual.conv1.weight"] = shaped({m.vision_width, 3, m.patch, m.patch});
  w["visual.positional_embedding"] = shaped({m.grid * m.grid + 1, m.vision_width});
  w["visual.proj"] = shaped({m.vision_width, m.embed});
  w["text_projection"] = shaped({m.text_width, m.embed});
  w["positional_embedding"] = shaped({77, m.text_width});
  w["token_embedding.weight"] = shaped({49408, m.text_width});
  w["ln_final.weight"] = shaped({m.text_width});
  for (int64_t i = 0; i < m.vision_layers; ++i)
    w["visual.transformer.resblocks." + std::to_string(i) + ".attn.in_proj_weight"] = shaped({1});
  for (int64_t i = 0; i < m.text_layers; ++i)
    w["transformer.resblocks." + std::to_string(i) + ".attn.in_proj_weight"] = shaped({1});
  return w;
}

TEST(ClipHParams, ReleasedVitModelsAreInferred) {
  const Released models[] = {{"ViT-B/32", 768, 12, 32, 7, 512, 512, 12},
                             {"ViT-B/16", 768, 12, 16, 14, 512, 512, 12},
                             {"ViT-L/14", 1024, 24, 14, 16, 768, 768, 12},
                             {"ViT-L/14@336px", 1024, 24, 14, 24, 768, 768, 12}};
  for (const Released& m : models) {
    const ClipHParams h = infer_hparams(shapes_of(m));
    EXPECT_EQ(h.vision_width, m.vision_width) << m.name;
    EXPECT_EQ(h.vision_layers, m.vision_layers) << m.name;
    EXPECT_EQ(h.vision_patch_size, m.patch) << m.name;
    EXPECT_EQ(h.image_resolution, m.patch * m.grid) << m.name;
    EXPECT_EQ(h.vision_heads, m.vision_width / 64) << m.name;
    EXPECT_EQ(h.embed_dim, m.embed) << m.name;
    EXPECT_EQ(h.text_width, m.text_width) << m.name;
    EXPECT_EQ(h.text_heads, m.text_width / 64) << m.name;
    EXPECT_EQ(h.text_layers, m.text_layers) << m.name;
    EXPECT_EQ(h.context_length, 77) << m.name;
  }
  EXPECT_EQ(infer_hparams(shapes_of(models[3])).image_resolution, 336);
}

TEST(ClipHParams, NonSquarePatchGridIsRejected) {
  StateDict w = shapes_of({"odd", 768, 12, 32, 7, 512, 512, 12});
  w["visual.positional_embedding"] = shaped({48, 768});
  EXPECT_THROW(infer_hparams(w), ModelError);
}

}  // namespace
}  // namespace r3m::clip
