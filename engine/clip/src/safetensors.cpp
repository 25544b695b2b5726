// safetensors: 8-byte little-endian header length, a JSON header of
// {name: {dtype, shape, data_offsets}}, then the raw little-endian data.
#include <ATen/ATen.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"

namespace r3m::clip {

namespace {

at::ScalarType safetensors_dtype(const std::string& dtype, const std::string& where) {
  static const std::map<std::string, at::ScalarType> types = {
      {"F32", at::kFloat}, {"F16", at::kHalf}, {"BF16", at::kBFloat16}, {"F64", at::kDouble},
      {"I64", at::kLong},  {"I32", at::kInt},  {"I16", at::kShort},     {"I8", at::kChar},
      {"U8", at::kByte},   {"BOOL", at::kBool}};
  const auto it = types.find(dtype);
  if (it == types.end()) throw ModelError(where + ": unsupported safetensors dtype " + dtype);
  return it->second;
}

std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileAccessError("cannot open weights file " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

at::Tensor make_tensor(const std::string& name, const nlohmann::json& info, const std::string& data,
                       size_t data_start, const std::string& where) {
  const at::ScalarType dtype = safetensors_dtype(info.at("dtype").get<std::string>(), where);
  const auto shape = info.at("shape").get<std::vector<int64_t>>();
  const auto offsets = info.at("data_offsets").get<std::vector<uint64_t>>();
  int64_t numel = 1;
  for (int64_t d : shape) numel *= d;
  if (offsets.size() != 2 || offsets[1] < offsets[0] ||
      offsets[1] - offsets[0] != static_cast<uint64_t>(numel) * at::elementSize(dtype))
    throw ModelError(where + ": tensor " + name + " has data offsets that do not match its shape");
  if (data_start + offsets[1] > data.size())
    throw ModelError(where + ": tensor " + name + " reaches past the end of the file (truncated?)");
  at::Tensor t = at::empty(shape, at::TensorOptions().dtype(dtype));
  std::memcpy(t.data_ptr(), data.data() + data_start + offsets[0], offsets[1] - offsets[0]);
  return t;
}

}  // namespace

StateDict read_safetensors(const std::filesystem::path& path) {
  const std::string where = "weights file " + path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileNotFoundError(where + " does not exist or is not a file");
  const std::string data = read_all(path);
  if (data.size() < 8) throw ModelError(where + " is too short to be a safetensors file");
  uint64_t header_len = 0;
  for (int i = 0; i < 8; ++i) header_len |= static_cast<uint64_t>(static_cast<unsigned char>(data[i])) << (8 * i);
  if (header_len > data.size() - 8) throw ModelError(where + ": safetensors header runs past the end (truncated?)");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(data.substr(8, header_len));
  } catch (const nlohmann::json::exception& e) {
    throw ModelError(where + ": safetensors header is not valid JSON (" + e.what() + ")");
  }
  if (!header.is_object()) throw ModelError(where + ": safetensors header is not a JSON object");
  StateDict out;
  for (const auto& [name, info] : header.items()) {
    if (name == "__metadata__") continue;
    try {
      out[name] = make_tensor(name, info, data, 8 + header_len, where);
    } catch (const nlohmann::json::exception& e) {
      throw ModelError(where + ": tensor " + name + " has a malformed header entry (" + e.what() + ")");
    }
  }
  return out;
}

}  // namespace r3m::clip
