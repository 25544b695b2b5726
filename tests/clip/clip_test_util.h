#pragma once
#include "../common/temp_dir.h"
// Shared fixtures of the CLIP tests: the tiny model, its golden outputs, and
// temporary folders.
#include <ATen/ATen.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "r3m/clip/clip.h"
#include "r3m/clip/weights.h"

namespace r3m::clip::test {

inline std::filesystem::path data_dir() { return std::filesystem::path(R3M_SHARED_DATA) / "clip"; }
inline std::filesystem::path tiny_weights() { return data_dir() / "tiny-clip.pt"; }
inline std::filesystem::path vocab_path() { return data_dir() / "bpe_simple_vocab_16e6.txt.gz"; }

/// The tiny model's weights, read once.
inline const StateDict& tiny_state_dict() {
  static const StateDict w = read_torch_save(tiny_weights());
  return w;
}

inline const nlohmann::json& golden() {
  static const nlohmann::json g = [] {
    std::ifstream in(data_dir() / "tiny-clip.golden.json");
    return nlohmann::json::parse(in);
  }();
  return g;
}

inline const Tokenizer& shared_tokenizer() {
  static const Tokenizer t = Tokenizer::load(vocab_path());
  return t;
}

inline at::Tensor json_vector(const nlohmann::json& j) {
  const auto v = j.get<std::vector<float>>();
  return at::tensor(at::ArrayRef<float>(v.data(), v.size()));
}

inline double cosine(const at::Tensor& a, const at::Tensor& b) {
  const at::Tensor x = a.to(at::kDouble).flatten(), y = b.to(at::kDouble).flatten();
  return (x.dot(y) / (x.norm() * y.norm())).item<double>();
}

inline double relative_l2(const at::Tensor& got, const at::Tensor& want) {
  const at::Tensor x = got.to(at::kDouble).flatten(), y = want.to(at::kDouble).flatten();
  return ((x - y).norm() / y.norm()).item<double>();
}

/// A fresh folder under the system temp dir, removed on destruction.
using TempDir = r3m::testing::TempDir;

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void write_file(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace r3m::clip::test
