// Writers for the format tests. They are independent of the engine's readers
// (the inverse name mapping is spelled out here again on purpose).
#include "format_writers.h"

#include <caffe2/serialize/inline_container.h>
#include <torch/script.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>

namespace r3m::clip::test {

namespace {

std::vector<std::string> split(const std::string& name) {
  std::vector<std::string> parts;
  size_t start = 0;
  for (size_t dot; (dot = name.find('.', start)) != std::string::npos; start = dot + 1)
    parts.push_back(name.substr(start, dot - start));
  parts.push_back(name.substr(start));
  return parts;
}

std::string safetensors_dtype(at::ScalarType t) {
  switch (t) {
    case at::kFloat: return "F32";
    case at::kHalf: return "F16";
    case at::kBFloat16: return "BF16";
    case at::kLong: return "I64";
    default: throw std::runtime_error("write_safetensors: unsupported dtype");
  }
}

// Block-local OpenAI names -> HF names.
const std::map<std::string, std::string>& hf_block_names() {
  static const std::map<std::string, std::string> names = {
      {"attn.out_proj.weight", "self_attn.out_proj.weight"}, {"attn.out_proj.bias", "self_attn.out_proj.bias"},
      {"ln_1.weight", "layer_norm1.weight"},                 {"ln_1.bias", "layer_norm1.bias"},
      {"ln_2.weight", "layer_norm2.weight"},                 {"ln_2.bias", "layer_norm2.bias"},
      {"mlp.c_fc.weight", "mlp.fc1.weight"},                 {"mlp.c_fc.bias", "mlp.fc1.bias"},
      {"mlp.c_proj.weight", "mlp.fc2.weight"},               {"mlp.c_proj.bias", "mlp.fc2.bias"}};
  return names;
}

void add_hf_block(const std::string& hf_prefix, const std::string& local, const at::Tensor& t, StateDict& out) {
  if (local == "attn.in_proj_weight" || local == "attn.in_proj_bias") {
    const std::string kind = local == "attn.in_proj_weight" ? "weight" : "bias";
    const auto qkv = t.chunk(3, 0);
    out[hf_prefix + "self_attn.q_proj." + kind] = qkv[0].contiguous();
    out[hf_prefix + "self_attn.k_proj." + kind] = qkv[1].contiguous();
    out[hf_prefix + "self_attn.v_proj." + kind] = qkv[2].contiguous();
  } else {
    out[hf_prefix + hf_block_names().at(local)] = t;
  }
}

}  // namespace

void write_torchscript(const StateDict& weights, const std::filesystem::path& path) {
  torch::jit::Module root("__torch__.TinyClip");
  std::map<std::string, torch::jit::Module> modules;
  for (const auto& [name, tensor] : weights) {
    const std::vector<std::string> parts = split(name);
    torch::jit::Module current = root;
    std::string prefix;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      prefix += "." + parts[i];
      auto it = modules.find(prefix);
      if (it == modules.end()) {
        torch::jit::Module child("__torch__.Sub" + std::to_string(modules.size()));
        current.register_module(parts[i], child);
        it = modules.emplace(prefix, child).first;
      }
      current = it->second;
    }
    current.register_parameter(parts.back(), tensor, /*is_buffer=*/false);
  }
  root.save(path.string());
}

void write_ordered_dict_copy(const std::filesystem::path& source, const std::filesystem::path& path) {
  caffe2::serialize::PyTorchStreamReader reader(source.string());
  caffe2::serialize::PyTorchStreamWriter writer(path.string());
  for (const std::string& record : reader.getAllRecords()) {
    if (record == "version" || record == ".data/version") continue;  // the writer adds its own
    auto [data, size] = reader.getRecord(record);
    std::string bytes(static_cast<const char*>(data.get()), size);
    if (record == "data.pkl") {
      // "\x80\x02}" (EMPTY_DICT) becomes OrderedDict(); before STOP, BUILD
      // sets {"_metadata": OrderedDict()} as torch.save(state_dict()) does.
      const std::string ordered = "ccollections\nOrderedDict\n)R";
      const std::string state = std::string("}X\x09\x00\x00\x00_metadata", 15) + ordered + "sb";
      bytes = bytes.substr(0, 2) + ordered + bytes.substr(3, bytes.size() - 4) + state + ".";
    }
    writer.writeRecord(record, bytes.data(), bytes.size());
  }
  writer.writeEndOfFile();
}

void write_safetensors(const StateDict& tensors, const std::filesystem::path& path) {
  nlohmann::json header = nlohmann::json::object();
  std::string data;
  for (const auto& [name, tensor] : tensors) {
    const at::Tensor t = tensor.contiguous();
    const size_t begin = data.size();
    data.append(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
    header[name] = {{"dtype", safetensors_dtype(t.scalar_type())},
                    {"shape", t.sizes().vec()},
                    {"data_offsets", {begin, data.size()}}};
  }
  header["__metadata__"] = {{"format", "pt"}};
  const std::string json = header.dump();
  std::ofstream out(path, std::ios::binary);
  const uint64_t n = json.size();
  for (int i = 0; i < 8; ++i) out.put(static_cast<char>((n >> (8 * i)) & 0xFF));
  out << json << data;
}

void write_hf_safetensors(const StateDict& weights, const std::filesystem::path& path) {
  static const std::map<std::string, std::string> plain = {
      {"token_embedding.weight", "text_model.embeddings.token_embedding.weight"},
      {"positional_embedding", "text_model.embeddings.position_embedding.weight"},
      {"ln_final.weight", "text_model.final_layer_norm.weight"},
      {"ln_final.bias", "text_model.final_layer_norm.bias"},
      {"visual.class_embedding", "vision_model.embeddings.class_embedding"},
      {"visual.conv1.weight", "vision_model.embeddings.patch_embedding.weight"},
      {"visual.positional_embedding", "vision_model.embeddings.position_embedding.weight"},
      {"visual.ln_pre.weight", "vision_model.pre_layrnorm.weight"},
      {"visual.ln_pre.bias", "vision_model.pre_layrnorm.bias"},
      {"visual.ln_post.weight", "vision_model.post_layernorm.weight"},
      {"visual.ln_post.bias", "vision_model.post_layernorm.bias"},
      {"logit_scale", "logit_scale"}};
  static const std::regex block(R"(^(visual\.)?transformer\.resblocks\.(\d+)\.(.*)$)");
  StateDict hf;
  for (const auto& [name, t] : weights) {
    std::smatch m;
    if (plain.count(name)) {
      hf[plain.at(name)] = t;
    } else if (name == "text_projection") {
      hf["text_projection.weight"] = t.t().contiguous();
    } else if (name == "visual.proj") {
      hf["visual_projection.weight"] = t.t().contiguous();
    } else if (std::regex_match(name, m, block)) {
      const std::string tower = m[1].matched ? "vision_model" : "text_model";
      add_hf_block(tower + ".encoder.layers." + m[2].str() + ".", m[3].str(), t, hf);
    }
  }
  hf["text_model.embeddings.position_ids"] = at::arange(77, at::kLong).unsqueeze(0);
  write_safetensors(hf, path);
}

}  // namespace r3m::clip::test
