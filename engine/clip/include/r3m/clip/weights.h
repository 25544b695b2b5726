#pragma once
/// Reading CLIP weights from the files users have: OpenAI's TorchScript
/// archives (ViT-B-32.pt, ...), torch.save'd state dicts (plain dict or the
/// OrderedDict of model.state_dict()), and Hugging Face safetensors of
/// CLIPModel. Every reader returns tensors under OpenAI's state-dict names.
#include <ATen/core/Tensor.h>

#include <filesystem>
#include <map>
#include <string>

namespace r3m::clip {

/// Tensors by OpenAI state-dict name ("visual.conv1.weight", ...), in the
/// dtype the file stores (fp32, fp16 or bf16), contiguous, CPU.
using StateDict = std::map<std::string, at::Tensor>;

/// The container a weights file turned out to be.
enum class WeightFormat {
  TorchScript,  ///< torch.jit archive (OpenAI's released .pt files)
  TorchSave,    ///< torch.save zip of a dict / OrderedDict of tensors
  Safetensors,  ///< Hugging Face safetensors (CLIPModel naming, remapped)
};

/// Human-readable name of a format ("torchscript", "state_dict", "safetensors").
std::string format_name(WeightFormat format);

/// A weights file read into memory.
struct LoadedWeights {
  StateDict tensors;    ///< OpenAI names
  WeightFormat format;  ///< what the file was
};

/// Detects the format from the file's content (not its extension) and reads
/// it. Zip archives are CRC-checked first; NaN or infinite weights are
/// refused. Throws FileNotFoundError / NotAFileError, ModelError naming the
/// problem (truncated or corrupted archive, not a model file, unsupported
/// pickle content, a safetensors layout with holes or overlaps).
LoadedWeights load_weights(const std::filesystem::path& path);

/// Reads a torch.save zip archive (dict or OrderedDict of tensors, optionally
/// nested under "state_dict"), CRC-checked. Names are kept as stored (a
/// "module." prefix is removed).
StateDict read_torch_save(const std::filesystem::path& path);

/// Reads the parameters and buffers of a TorchScript archive (dotted names);
/// load_weights CRC-checks the archive before calling this.
StateDict read_torchscript(const std::filesystem::path& path);

/// Reads a safetensors file as stored (no renaming).
StateDict read_safetensors(const std::filesystem::path& path);

/// Maps Hugging Face CLIPModel names (text_model.*, vision_model.*,
/// separate q/k/v projections, [out,in] projection weights) onto OpenAI's
/// names and fused in_proj layout. Names already in OpenAI form pass through.
StateDict from_hf_clip(const StateDict& hf);

}  // namespace r3m::clip
