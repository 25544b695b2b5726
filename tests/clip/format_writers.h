#pragma once
// Test-only writers that turn the shared tiny model into the other weight
// formats users have: TorchScript archive, OrderedDict torch.save, HF safetensors.
#include <filesystem>
#include <string>

#include "r3m/clip/weights.h"

namespace r3m::clip::test {

/// Saves `weights` as a TorchScript archive of nested modules (as OpenAI's).
void write_torchscript(const StateDict& weights, const std::filesystem::path& path);

/// Rewrites the torch.save archive `source` so that its top-level dict is the
/// collections.OrderedDict (with _metadata state) that model.state_dict() gives.
void write_ordered_dict_copy(const std::filesystem::path& source, const std::filesystem::path& path);

/// Maps OpenAI names to Hugging Face CLIPModel names (split q/k/v, [out,in]
/// projections) and writes a safetensors file, plus an unused position_ids.
void write_hf_safetensors(const StateDict& weights, const std::filesystem::path& path);

/// Writes tensors as they are into a safetensors file.
void write_safetensors(const StateDict& tensors, const std::filesystem::path& path);

}  // namespace r3m::clip::test
