// safetensors: 8-byte little-endian header length, a JSON header of
// {name: {dtype, shape, data_offsets}}, then the raw little-endian data.
#include <ATen/ATen.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "r3m/clip/weights.h"
#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m::clip {

namespace {

at::ScalarType safetensors_dtype(const std::string& dtype, const std::string& where) {
  static const std::map<std::string, at::ScalarType> types = {
      {"F32", at::kFloat}, {"F16", at::kHalf}, {"BF16", at::kBFloat16}, {"F64", at::kDouble},
      {"I64", at::kLong},  {"I32", at::kInt},  {"I16", at::kShort},     {"I8", at::kChar},
      {"U8", at::kByte},   {"BOOL", at::kBool}};
  const auto it = types.find(dtype);
  if (it == types.end()) throw ModelError(where + ": unsupported safetensors dtype " + printable(dtype, 40));
  return it->second;
}

std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileAccessError("cannot open weights file " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// Where one tensor's bytes lie, checked against the file before anything is
// allocated: every sum and product is overflow-checked (a header can declare
// offsets near 2^64 or shapes like [2^62, 4]).
struct TensorEntry {
  std::string name;
  at::ScalarType dtype;
  std::vector<int64_t> shape;
  uint64_t begin = 0, end = 0;  // data_offsets, relative to the data section
};

TensorEntry parse_entry(const std::string& name, const nlohmann::json& info, uint64_t data_size,
                        const std::string& where) {
  const std::string what = where + ": tensor " + printable(name, 80);
  if (!info.is_object()) throw ModelError(what + " has a header entry that is not an object");
  TensorEntry e{name, safetensors_dtype(info.at("dtype").get<std::string>(), where), {}, 0, 0};
  const nlohmann::json& shape = info.at("shape");
  const nlohmann::json& offsets = info.at("data_offsets");
  if (!shape.is_array() || shape.size() > 16) throw ModelError(what + " has a shape that is not a list of <= 16 sizes");
  uint64_t bytes = at::elementSize(e.dtype);
  for (const auto& d : shape) {
    if (!d.is_number_unsigned()) throw ModelError(what + " has a negative or non-integer size " + d.dump());
    const uint64_t n = d.get<uint64_t>();
    if (n > uint64_t{INT64_MAX} || __builtin_mul_overflow(bytes, n, &bytes))
      throw ModelError(what + " declares a shape " + shape.dump() + " too large for any file");
    e.shape.push_back(static_cast<int64_t>(n));
  }
  if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
      !offsets[1].is_number_unsigned())
    throw ModelError(what + " needs data_offsets [begin, end] of two non-negative integers, got " + offsets.dump());
  e.begin = offsets[0].get<uint64_t>();
  e.end = offsets[1].get<uint64_t>();
  if (e.end < e.begin || e.end - e.begin != bytes)
    throw ModelError(what + " has data offsets that do not match its shape");
  if (e.end > data_size) throw ModelError(what + " reaches past the end of the file (truncated?)");
  return e;
}

// The format's own rule: the tensors tile the data section exactly, without
// holes or overlaps. A header length off by one shifts every tensor and
// breaks this, where it would otherwise read misaligned data silently.
void check_layout(std::vector<TensorEntry> entries, uint64_t data_size, const std::string& where) {
  std::sort(entries.begin(), entries.end(), [](const TensorEntry& a, const TensorEntry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  uint64_t expected = 0;
  for (const TensorEntry& e : entries) {
    if (e.begin != expected)
      throw ModelError(where + ": tensor " + printable(e.name, 80) + " starts at byte " + std::to_string(e.begin) +
                       " of the data section, expected " + std::to_string(expected) +
                       " (overlapping tensors or a wrong header length; the file is damaged)");
    expected = e.end;
  }
  if (expected != data_size)
    throw ModelError(where + ": the tensors cover " + std::to_string(expected) + " of the " +
                     std::to_string(data_size) + " data bytes (wrong header length or trailing bytes; damaged file?)");
}

at::Tensor make_tensor(const TensorEntry& e, const char* data) {
  at::Tensor t = at::empty(e.shape, at::TensorOptions().dtype(e.dtype));
  if (e.end > e.begin) std::memcpy(t.data_ptr(), data + e.begin, e.end - e.begin);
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
  const uint64_t data_size = data.size() - 8 - header_len;
  std::vector<TensorEntry> entries;
  for (const auto& [name, info] : header.items()) {
    if (name == "__metadata__") continue;
    try {
      entries.push_back(parse_entry(name, info, data_size, where));
    } catch (const nlohmann::json::exception& e) {
      throw ModelError(where + ": tensor " + printable(name, 80) + " has a malformed header entry (" + e.what() + ")");
    }
  }
  check_layout(entries, data_size, where);
  StateDict out;
  for (const TensorEntry& e : entries) out[e.name] = make_tensor(e, data.data() + 8 + header_len);
  return out;
}

}  // namespace r3m::clip
