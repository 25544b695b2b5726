// Format detection, torch.save archives and the Hugging Face name mapping.
#include "r3m/clip/weights.h"

#include <ATen/ATen.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>

#include "pickle_reader.h"
#include "torch_zip.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"
#include "r3m/core/zip_check.h"

namespace r3m::clip {

namespace {

void check_is_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw FileNotFoundError("weights file " + path.string() +
                            " does not exist; run `textr3mesh-cli fetch-model ViT-B/32` or pass a .pt/.safetensors file");
  if (!std::filesystem::is_regular_file(path, ec)) throw NotAFileError(path.string() + " is not a regular file");
}

std::string read_head(const std::filesystem::path& path, size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileAccessError("cannot open weights file " + path.string());
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<size_t>(in.gcount()));
  return head;
}

bool looks_like_safetensors(const std::string& head) {
  if (head.size() < 9) return false;
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(static_cast<unsigned char>(head[i])) << (8 * i);
  return n > 1 && n < (uint64_t{1} << 31) && head[8] == '{';
}

// libtorch's zip reader checks no CRCs: verify every record first, so that
// flipped bits are refused instead of loaded.
void verify_zip(const std::filesystem::path& path) {
  try {
    verify_zip_archive(path);
  } catch (const ParseError& e) {
    throw ModelError(std::string("weights file ") + e.what());
  }
}

// Reads a verified torch.save archive.
StateDict read_verified_torch_save(const std::filesystem::path& path);

// min and max propagate NaN and show +-inf: one pass and no bool tensor,
// 9x faster than isfinite().all() on ViT-B/32 (r3m_bench_weights). libtorch
// 1.13 has no aminmax for fp16/bf16 on CPU: those take the slower check.
bool all_finite(const at::Tensor& t) {
  if (!at::isFloatingType(t.scalar_type()) || t.numel() == 0) return true;
  if (t.scalar_type() != at::kFloat && t.scalar_type() != at::kDouble) return at::isfinite(t).all().item<bool>();
  const auto [lo, hi] = at::aminmax(t);
  return std::isfinite(lo.item<double>()) && std::isfinite(hi.item<double>());
}

// Damaged weights show up as NaN embeddings much later; name the tensor now.
void require_finite(const StateDict& tensors, const std::filesystem::path& path) {
  for (const auto& [name, t] : tensors) {
    if (!all_finite(t))
      throw ModelError("weights file " + path.string() + ": tensor " + printable(name, 80) +
                       " holds NaN or infinite values; the file is damaged, fetch or export it again");
  }
}

std::string where_of(const std::filesystem::path& path) { return "weights file " + path.string(); }

// Checkpoints of wrapped models prefix every name; the model does not care.
std::string strip_prefixes(std::string name) {
  for (const char* prefix : {"state_dict.", "module."})
    if (name.rfind(prefix, 0) == 0) name = name.substr(std::strlen(prefix));
  return name;
}

// One HF tensor name -> OpenAI name; empty when it is a q/k/v part or unknown.
std::string hf_block_name(const std::string& rest) {
  static const std::array<std::pair<const char*, const char*>, 8> parts = {{
      {"self_attn.out_proj.weight", "attn.out_proj.weight"},
      {"self_attn.out_proj.bias", "attn.out_proj.bias"},
      {"layer_norm1.weight", "ln_1.weight"},
      {"layer_norm1.bias", "ln_1.bias"},
      {"layer_norm2.weight", "ln_2.weight"},
      {"layer_norm2.bias", "ln_2.bias"},
      {"mlp.fc1.weight", "mlp.c_fc.weight"},
      {"mlp.fc1.bias", "mlp.c_fc.bias"},
  }};
  for (const auto& [hf, openai] : parts)
    if (rest == hf) return openai;
  if (rest == "mlp.fc2.weight") return "mlp.c_proj.weight";
  if (rest == "mlp.fc2.bias") return "mlp.c_proj.bias";
  return {};
}

const std::map<std::string, std::string>& hf_plain_names() {
  static const std::map<std::string, std::string> names = {
      {"text_model.embeddings.token_embedding.weight", "token_embedding.weight"},
      {"text_model.embeddings.position_embedding.weight", "positional_embedding"},
      {"text_model.final_layer_norm.weight", "ln_final.weight"},
      {"text_model.final_layer_norm.bias", "ln_final.bias"},
      {"vision_model.embeddings.class_embedding", "visual.class_embedding"},
      {"vision_model.embeddings.patch_embedding.weight", "visual.conv1.weight"},
      {"vision_model.embeddings.position_embedding.weight", "visual.positional_embedding"},
      {"vision_model.pre_layrnorm.weight", "visual.ln_pre.weight"},
      {"vision_model.pre_layrnorm.bias", "visual.ln_pre.bias"},
      {"vision_model.post_layernorm.weight", "visual.ln_post.weight"},
      {"vision_model.post_layernorm.bias", "visual.ln_post.bias"},
      {"logit_scale", "logit_scale"}};
  return names;
}

std::string shape_text(const at::Tensor& t) {
  std::string out = "[";
  for (int64_t d = 0; d < t.dim(); ++d) out += (d ? "," : "") + std::to_string(t.size(d));
  return out + "]";
}

// HF stores Linear [embed, width]; OpenAI the transpose. Anything but 2-D
// made at::Tensor::t() throw c10::Error out of the loader.
at::Tensor transposed_projection(const at::Tensor& t, const std::string& name) {
  if (t.dim() != 2)
    throw ModelError("safetensors tensor " + name + " must be 2-D [embed, width], got " + shape_text(t) +
                     "; is this a CLIPModel checkpoint?");
  return t.t().contiguous();
}

// q/k/v projections of one block, fused in the order nn.MultiheadAttention
// uses; they must agree in shape and dtype for at::cat (which threw
// c10::Error on parts of different sizes, or of no dimension).
void fuse_qkv(const StateDict& hf, const std::string& hf_block, const std::string& openai_block, StateDict& out) {
  for (const char* kind : {"weight", "bias"}) {
    std::vector<at::Tensor> parts;
    for (const char* proj : {"q_proj", "k_proj", "v_proj"}) {
      const auto it = hf.find(hf_block + "self_attn." + proj + "." + kind);
      if (it == hf.end())
        throw ModelError("safetensors weights lack " + hf_block + "self_attn." + proj + "." + kind +
                         "; is this a complete CLIPModel checkpoint?");
      parts.push_back(it->second);
    }
    for (const at::Tensor& p : parts) {
      if (p.dim() == 0 || !p.sizes().equals(parts[0].sizes()) || p.scalar_type() != parts[0].scalar_type())
        throw ModelError("safetensors tensors " + hf_block + "self_attn.{q,k,v}_proj." + kind +
                         " must share one shape and dtype of at least 1 dimension, got " + shape_text(parts[0]) +
                         ", " + shape_text(parts[1]) + ", " + shape_text(parts[2]) + "; the file is damaged");
    }
    out[openai_block + "attn.in_proj_" + kind] = at::cat(parts, 0).contiguous();
  }
}

}  // namespace

std::string format_name(WeightFormat format) {
  switch (format) {
    case WeightFormat::TorchScript: return "torchscript";
    case WeightFormat::TorchSave: return "state_dict";
    case WeightFormat::Safetensors: return "safetensors";
  }
  return "unknown";
}

StateDict read_torch_save(const std::filesystem::path& path) {
  check_is_file(path);
  verify_zip(path);
  return read_verified_torch_save(path);
}

namespace {

StateDict read_verified_torch_save(const std::filesystem::path& path) {
  const std::string where = where_of(path);
  auto zip = detail::open_torch_zip(path, where);
  const std::string pickle = detail::read_zip_record(*zip, "data.pkl", where);
  const auto loader = [&](const std::string& key) { return detail::read_zip_record_bytes(*zip, "data/" + key, where); };
  StateDict stored = detail::unpickle_state_dict(pickle, loader, where);
  StateDict out;
  for (auto& [name, tensor] : stored) out[strip_prefixes(name)] = tensor;
  return out;
}

LoadedWeights read_any(const std::filesystem::path& path, const std::string& head) {
  if (head.rfind("PK\x03\x04", 0) == 0) {
    verify_zip(path);
    auto zip = detail::open_torch_zip(path, where_of(path));
    if (zip->hasRecord("constants.pkl") || zip->hasRecord("code/__torch__.py"))
      return {read_torchscript(path), WeightFormat::TorchScript};
    if (!zip->hasRecord("data.pkl"))
      throw ModelError("weights file " + path.string() +
                       " is a zip archive but neither a torch.save file nor a TorchScript model");
    zip.reset();
    return {read_verified_torch_save(path), WeightFormat::TorchSave};
  }
  if (looks_like_safetensors(head)) return {from_hf_clip(read_safetensors(path)), WeightFormat::Safetensors};
  if (head.size() >= 2 && static_cast<unsigned char>(head[0]) == 0x80)
    throw ModelError("weights file " + path.string() +
                     " uses the legacy (pre-1.6) torch.save format; re-save it with a current PyTorch");
  throw ModelError("weights file " + path.string() +
                   " is not a model file (expected a TorchScript/torch.save .pt archive or .safetensors)");
}

}  // namespace

StateDict from_hf_clip(const StateDict& hf) {
  static const std::regex block(R"(^(text_model|vision_model)\.encoder\.layers\.(\d+)\.(.*)$)");
  StateDict out;
  for (const auto& [name, tensor] : hf) {
    std::smatch m;
    if (const auto plain = hf_plain_names().find(name); plain != hf_plain_names().end()) {
      out[plain->second] = tensor;
    } else if (name == "text_projection.weight") {
      out["text_projection"] = transposed_projection(tensor, name);
    } else if (name == "visual_projection.weight") {
      out["visual.proj"] = transposed_projection(tensor, name);
    } else if (std::regex_match(name, m, block)) {
      const std::string hf_block = m[1].str() + ".encoder.layers." + m[2].str() + ".";
      const std::string openai_block =
          std::string(m[1] == "text_model" ? "" : "visual.") + "transformer.resblocks." + m[2].str() + ".";
      if (const std::string mapped = hf_block_name(m[3].str()); !mapped.empty()) {
        out[openai_block + mapped] = tensor;
      } else if (m[3].str().rfind("self_attn.q_proj.", 0) == 0 && !out.count(openai_block + "attn.in_proj_weight")) {
        fuse_qkv(hf, hf_block, openai_block, out);
      }
    } else if (name.rfind("text_model.", 0) != 0 && name.rfind("vision_model.", 0) != 0) {
      out[name] = tensor;  // already OpenAI naming (or unrelated: ignored later)
    }
  }
  return out;
}

LoadedWeights load_weights(const std::filesystem::path& path) {
  check_is_file(path);
  LoadedWeights weights = read_any(path, read_head(path, 16));
  require_finite(weights.tensors, path);
  return weights;
}

}  // namespace r3m::clip
