// Writes the seed corpora of the harnesses (tests/data/fuzz_seeds/<target>/):
// small valid files of every format the readers accept, written by the same
// writers the tests use, their record-mode listings (zip_records.h), and a
// few hostile inputs from the regression tests. Usage:
//   r3m_fuzz_make_seeds OUT_DIR
#include <ATen/ATen.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "../clip/format_writers.h"
#include "r3m/mesh/primitives.h"
#include "r3m/stylize/config.h"
#include "r3m/stylize/session.h"
#include "zip_records.h"

namespace fs = std::filesystem;

namespace {

fs::path out_dir;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = out_dir / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A literal with its NUL bytes.
template <size_t N>
std::string bin(const char (&bytes)[N]) {
  return std::string(bytes, N - 1);
}

std::string record(const std::vector<r3m::fuzz::ZipRecord>& records, const std::string& name) {
  for (const auto& r : records)
    if (r.name == name) return r.bytes;
  throw std::runtime_error("no record " + name);
}

// Four small tensors in the dtypes CLIP files use, under OpenAI names.
r3m::clip::StateDict tiny_weights() {
  at::manual_seed(1);
  r3m::clip::StateDict w;
  w["positional_embedding"] = at::randn({5, 8});
  w["visual.conv1.weight"] = at::randn({4, 3, 2, 2}).to(at::kHalf);
  w["token_embedding.weight"] = at::randn({6, 8}).to(at::kBFloat16);
  w["logit_scale"] = at::tensor(4.6f);
  return w;
}

// Hugging Face CLIPModel names of one text block and the projections.
r3m::clip::StateDict tiny_hf_weights() {
  at::manual_seed(2);
  r3m::clip::StateDict w;
  const std::string block = "text_model.encoder.layers.0.";
  for (const char* p : {"q_proj", "k_proj", "v_proj", "out_proj"}) {
    w[block + "self_attn." + p + ".weight"] = at::randn({4, 4});
    w[block + "self_attn." + p + ".bias"] = at::randn({4});
  }
  w[block + "layer_norm1.weight"] = at::ones({4});
  w[block + "mlp.fc1.weight"] = at::randn({8, 4}).to(at::kHalf);
  w["text_projection.weight"] = at::randn({3, 4});
  w["visual_projection.weight"] = at::randn({3, 4});
  w["text_model.embeddings.position_ids"] = at::arange(5, at::kLong).unsqueeze(0);
  return w;
}

std::string safetensors_bytes(const r3m::clip::StateDict& w, const fs::path& scratch) {
  r3m::clip::test::write_safetensors(w, scratch);
  return slurp(scratch);
}

// The header-mode input of fuzz_safetensors: "R3MST\n" + JSON + '\0' + data.
std::string header_mode(const std::string& file) {
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(static_cast<unsigned char>(file[i])) << (8 * i);
  return "R3MST\n" + file.substr(8, n) + '\0' + file.substr(8 + n);
}

std::string binunicode(const std::string& s) {
  std::string out = "X";
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((s.size() >> (8 * i)) & 0xFF));
  return out + s;
}

std::string small_int(int64_t v) { return v < 256 ? "K" + std::string(1, static_cast<char>(v)) : "M" + std::string{static_cast<char>(v & 0xFF), static_cast<char>(v >> 8)}; }

// What Python's torch.save writes for a dict of tensors (protocol 2, as in
// tests/clip/test_hostile_files.cpp's builder): libtorch's C++ pickle_save
// writes typed dicts (restore_type_tag) that torch.load files never hold.
void write_python_torch_save(const r3m::clip::StateDict& w, const fs::path& path) {
  static const std::map<at::ScalarType, const char*> storage = {
      {at::kFloat, "FloatStorage"}, {at::kHalf, "HalfStorage"}, {at::kBFloat16, "BFloat16Storage"}};
  std::string pickle = std::string("\x80\x02}q\x00(", 6);
  std::vector<r3m::fuzz::ZipRecord> records;
  for (const auto& [name, tensor] : w) {
    const at::Tensor t = tensor.contiguous();
    const std::string key = std::to_string(records.size());
    std::string size = "(", stride = "(";
    for (int64_t d = 0; d < t.dim(); ++d) size += small_int(t.size(d)), stride += small_int(t.stride(d));
    pickle += binunicode(name) + "ctorch._utils\n_rebuild_tensor_v2\n((" + binunicode("storage") + "ctorch\n" +
              storage.at(t.scalar_type()) + "\n" + binunicode(key) + binunicode("cpu") + small_int(t.numel()) + "tQ" +
              small_int(0) + size + "t" + stride + "t\x89" + "ccollections\nOrderedDict\n)R" + "tR";
    records.push_back({"data/" + key, false, std::string(static_cast<const char*>(t.data_ptr()), t.nbytes())});
  }
  records.insert(records.begin(), {"data.pkl", false, pickle + "u."});
  r3m::fuzz::write_zip(path.string(), records);
}

void weight_seeds(const fs::path& scratch) {
  const r3m::clip::StateDict w = tiny_weights();
  write_python_torch_save(w, scratch / "save.pt");
  const std::string torch_save = slurp(scratch / "save.pt");
  r3m::clip::test::write_ordered_dict_copy(scratch / "save.pt", scratch / "ordered.pt");
  r3m::clip::test::write_torchscript(w, scratch / "script.pt");
  const auto save_records = r3m::fuzz::read_zip((scratch / "save.pt").string());
  const auto ordered_records = r3m::fuzz::read_zip((scratch / "ordered.pt").string());
  const auto script_records = r3m::fuzz::read_zip((scratch / "script.pt").string());

  put("weights", "torch_save.pt", torch_save);
  put("weights", "ordered_dict.pt", slurp(scratch / "ordered.pt"));
  put("weights", "torchscript.pt", slurp(scratch / "script.pt"));
  put("weights", "torch_save.records", r3m::fuzz::encode_records(save_records));
  put("weights", "ordered_dict.records", r3m::fuzz::encode_records(ordered_records));
  put("weights", "torchscript.records", r3m::fuzz::encode_records(script_records));
  put("weights", "hf.safetensors", safetensors_bytes(tiny_hf_weights(), scratch / "hf.safetensors"));
  put("weights", "legacy.pt", bin("\x80\x02\x8a\x0a" "lz\xfc\x9c" "F\xf9 j\xa8P\x19."));

  put("pickle", "torch_save.pkl", record(save_records, "data.pkl"));
  put("pickle", "ordered_dict.pkl", record(ordered_records, "data.pkl"));
  put("pickle", "self_reference.pkl", bin("\x80\x02}q\x00X\x01\x00\x00\x00" "ah\x00s."));
  put("pickle", "os_system.pkl", bin("\x80\x02" "cos\nsystem\n(X\x02\x00\x00\x00" "lstR."));

  put("zip", "torch_save.pt", torch_save);
  put("zip", "torchscript.pt", slurp(scratch / "script.pt"));
  std::vector<r3m::fuzz::ZipRecord> deflated = save_records;
  for (auto& r : deflated) r.deflate = true;
  r3m::fuzz::write_zip((scratch / "deflated.pt").string(), deflated);
  put("zip", "deflated.pt", slurp(scratch / "deflated.pt"));

  const std::string st = safetensors_bytes(w, scratch / "w.safetensors");
  put("safetensors", "openai.safetensors", st);
  put("safetensors", "openai.header", header_mode(st));
  const std::string hf = safetensors_bytes(tiny_hf_weights(), scratch / "hf.safetensors");
  put("safetensors", "hf.safetensors", hf);
  put("safetensors", "hf.header", header_mode(hf));
}

class MeanGuidance : public r3m::Guidance {
 public:
  at::Tensor loss(const r3m::RenderSet& set) override { return set.images.mean(); }
  std::string describe() const override { return "mean"; }
};

void checkpoint_seeds(const fs::path& scratch) {
  r3m::StylizeConfig c;
  c.iterations = 10;
  c.n_views = 1;
  c.render_size = 16;
  c.nsf.width = 8;
  c.nsf.fourier_features = 4;
  c.nsf.base_layers = 1;
  c.nsf.head_layers = 1;
  c.remesh = false;
  c.threads = 1;
  for (int steps : {0, 2}) {
    r3m::Session session(r3m::make_cube(), c, std::make_unique<MeanGuidance>());
    for (int i = 0; i < steps; ++i) session.step();
    const fs::path path = scratch / ("checkpoint" + std::to_string(steps) + ".pt");
    session.save_checkpoint(path);
    const std::string name = "after_" + std::to_string(steps);
    put("checkpoint", name + ".pt", slurp(path));
    put("checkpoint", name + ".records", r3m::fuzz::encode_records(r3m::fuzz::read_zip(path.string())));
  }
}

void config_seeds() {
  put("config", "default.json", r3m::config_to_json(r3m::StylizeConfig{}));
  put("config", "partial.json", R"({"iterations": 40, "nsf": {"width": 64}, "prompts": ["a vase"]})");
  put("config", "prompts.json", R"({"prompts": [{"text": "a candle", "weight": 0.5}, "wood"], "background": [1, 0, 0.5]})");
  put("config", "legacy.json", R"({"bf16": true, "seed": 18446744073709551615, "render_size": 1e2})");
  put("config", "remesh.json", R"({"remesh_options": {"alpha": 0.5}, "precision": "fp32", "draft": true})");
  const std::pair<const char*, const char*> fields[] = {
      {"learning_rate", "0.001"}, {"prompts", "[\"a\", {\"text\": \"b\"}]"}, {"background", "1,0,0"},
      {"bf16", "true"},           {"nsf.sigma", "12"},                        {"precision", "bf16"},
      {"image_prompt", "cat.png"}};
  for (const auto& [field, value] : fields)
    put("config", std::string("set_") + field, std::string(field) + '\0' + value);
}

void tokenizer_seeds() {
  const std::pair<const char*, std::string> texts[] = {
      {"prompt", "a candle made of colorful crochet"},
      {"case_space", "A Red\t\n  CHAIR\u3000made of\u00a0 WOOD "},
      {"entities", "fish &amp;amp; chips &#65;&#x42; &eacute;&nbsp;&bogus; &#0; &#x110000;"},
      {"unicode", "CAF\xC3\x89 \xE2\x98\x95 \xF0\x9F\x8D\x95 \xCE\xA3\xCF\x82 123 it's they're"},
      {"invalid_utf8", "bad \xC3 \xE2\x82 \xF0\x9F\x8D \xFF\xFE \xC0\xAF \xED\xA0\x80 tail"},
      {"special", "<|startoftext|>hello<|endoftext|> <|ENDOFTEXT|>"},
      {"long", std::string(80, 'x') + " " + std::string(200, '!')}};
  for (const auto& [name, text] : texts) put("tokenizer", name, text);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: r3m_fuzz_make_seeds OUT_DIR\n";
    return 2;
  }
  out_dir = argv[1];
  const fs::path scratch = fs::temp_directory_path() / "r3m-fuzz-seeds";
  fs::create_directories(scratch);
  weight_seeds(scratch);
  checkpoint_seeds(scratch);
  config_seeds();
  tokenizer_seeds();
  fs::remove_all(scratch);
  return 0;
}
