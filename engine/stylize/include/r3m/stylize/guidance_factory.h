#pragma once
/// Builds the guidance a config names (CLIP text / image prompts, a target
/// mesh), shared by the CLI and the viewer.
#include <filesystem>
#include <memory>

#include "r3m/clip/clip.h"
#include "r3m/guidance/guidance.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/session.h"

namespace r3m {

/// Where a config's CLIP files are: its own paths, else the fetch-model cache
/// (ViT-B/32, the Text2Mesh model).
struct ClipPaths {
  std::filesystem::path weights, vocab;
  bool exist() const;  ///< both files present
};
ClipPaths clip_paths(const StylizeConfig& config);

/// Whether the config asks for CLIP (text or image prompts).
bool needs_clip(const StylizeConfig& config);

/// Loads the config's CLIP model. Throws FileNotFoundError with the
/// fetch-model command when the weights are missing.
clip::Clip load_clip(const StylizeConfig& config);

/// The combined guidance of `config`. `model` is used for its prompts when
/// given (the viewer keeps one loaded); otherwise it is loaded here. Throws
/// ConfigError when the config names no guidance at all.
std::unique_ptr<Guidance> make_guidance(const StylizeConfig& config, const clip::Clip* model = nullptr);

/// The MES scorer of config.score_model (docs/evaluate.md): the weighted mean
/// of the text prompts' MES, with the config's vocabulary; an empty function
/// when score_model is "". Throws FileNotFoundError for missing weights and
/// ConfigError when there is no text prompt to score against.
MeshScorer make_scorer(const StylizeConfig& config);

}  // namespace r3m
