#pragma once
// CLIP ViT-B/32-shaped state dict with random weights, for benchmarks that
// need real model sizes without the real (undownloadable here) weights.
#include <ATen/ATen.h>

#include <cmath>
#include <string>

#include "r3m/clip/weights.h"

namespace r3m::testing {

inline void add_tower(clip::StateDict& w, const std::string& prefix, int64_t layers, int64_t width) {
  const double s = 1.0 / std::sqrt(static_cast<double>(width));
  for (int64_t i = 0; i < layers; ++i) {
    const std::string p = prefix + std::to_string(i) + ".";
    w[p + "ln_1.weight"] = at::ones({width});
    w[p + "ln_1.bias"] = at::zeros({width});
    w[p + "ln_2.weight"] = at::ones({width});
    w[p + "ln_2.bias"] = at::zeros({width});
    w[p + "attn.in_proj_weight"] = at::randn({3 * width, width}) * s;
    w[p + "attn.in_proj_bias"] = at::zeros({3 * width});
    w[p + "attn.out_proj.weight"] = at::randn({width, width}) * s;
    w[p + "attn.out_proj.bias"] = at::zeros({width});
    w[p + "mlp.c_fc.weight"] = at::randn({4 * width, width}) * s;
    w[p + "mlp.c_fc.bias"] = at::zeros({4 * width});
    w[p + "mlp.c_proj.weight"] = at::randn({width, 4 * width}) * (s / 2);
    w[p + "mlp.c_proj.bias"] = at::zeros({width});
  }
}

/// ViT-B/32 vision tower (224 px, 12 x 768); a small text tower (1 x 64) over
/// the full 49408-token vocabulary, so real prompts can be embedded.
inline clip::StateDict vit_b32_weights() {
  constexpr int64_t kRes = 224, kPatch = 32, kWidth = 768, kLayers = 12, kEmbed = 512;
  constexpr int64_t kTokens = (kRes / kPatch) * (kRes / kPatch) + 1;
  at::manual_seed(0);
  clip::StateDict w;
  w["visual.conv1.weight"] = at::randn({kWidth, 3, kPatch, kPatch}) * 0.02;
  w["visual.class_embedding"] = at::randn({kWidth}) * 0.02;
  w["visual.positional_embedding"] = at::randn({kTokens, kWidth}) * 0.01;
  w["visual.ln_pre.weight"] = at::ones({kWidth});
  w["visual.ln_pre.bias"] = at::zeros({kWidth});
  w["visual.ln_post.weight"] = at::ones({kWidth});
  w["visual.ln_post.bias"] = at::zeros({kWidth});
  w["visual.proj"] = at::randn({kWidth, kEmbed}) * 0.03;
  add_tower(w, "visual.transformer.resblocks.", kLayers, kWidth);
  w["token_embedding.weight"] = at::randn({49408, 64}) * 0.02;
  w["positional_embedding"] = at::randn({77, 64}) * 0.01;
  w["ln_final.weight"] = at::ones({64});
  w["ln_final.bias"] = at::zeros({64});
  w["text_projection"] = at::randn({64, kEmbed});
  w["logit_scale"] = at::full({}, 4.6052);
  add_tower(w, "transformer.resblocks.", 1, 64);
  return w;
}

}  // namespace r3m::testing
