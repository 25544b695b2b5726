#pragma once
// An independent reader of the GLB container (glTF 2.0 spec, section 4.4)
// for the tests: checks the 12-byte header, the JSON chunk (space-padded) and
// the BIN chunk (zero-padded), both 4-byte aligned, field by field, without
// tinygltf.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace r3m::testing {

inline std::uint32_t glb_u32(const std::string& bytes, std::size_t at) {
  std::uint32_t value = 0;
  std::memcpy(&value, bytes.data() + at, 4);  // GLB is little-endian, as is this machine
  return value;
}

struct GlbFile {
  nlohmann::json json;
  std::string bin;
};

inline GlbFile parse_glb(const std::string& bytes) {
  GlbFile glb;
  EXPECT_GE(bytes.size(), 20u);
  if (bytes.size() < 20) return glb;
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(glb_u32(bytes, 4), 2u) << "version";
  EXPECT_EQ(glb_u32(bytes, 8), bytes.size()) << "header length is the file's";
  const std::uint32_t json_length = glb_u32(bytes, 12);
  EXPECT_EQ(glb_u32(bytes, 16), 0x4E4F534Au) << "first chunk is JSON";
  EXPECT_EQ(json_length % 4, 0u);
  glb.json = nlohmann::json::parse(bytes.substr(20, json_length));
  const std::size_t bin_at = 20 + std::size_t{json_length};
  if (bin_at < bytes.size()) {
    const std::uint32_t bin_length = glb_u32(bytes, bin_at);
    EXPECT_EQ(glb_u32(bytes, bin_at + 4), 0x004E4942u) << "second chunk is BIN";
    EXPECT_EQ(bin_length % 4, 0u);
    EXPECT_EQ(bin_at + 8 + bin_length, bytes.size()) << "nothing after the BIN chunk";
    glb.bin = bytes.substr(bin_at + 8, bin_length);
  }
  return glb;
}

// The bytes an accessor (tightly packed, as the writer lays them out) or an
// image's bufferView covers.
inline std::string glb_view_bytes(const GlbFile& glb, int view_index, std::size_t extra_offset, std::size_t length) {
  const auto& view = glb.json["bufferViews"][view_index];
  const std::size_t offset = view.value("byteOffset", std::size_t{0}) + extra_offset;
  EXPECT_EQ(offset % 4, 0u) << "alignment";
  EXPECT_LE(length, view["byteLength"].get<std::size_t>());
  EXPECT_LE(offset + length, glb.bin.size());
  if (offset + length > glb.bin.size()) return std::string(length, '\0');
  return glb.bin.substr(offset, length);
}

/// Rows of a FLOAT accessor, `width` components each, flattened.
inline std::vector<float> glb_floats(const GlbFile& glb, int accessor_index, int width) {
  const auto& accessor = glb.json["accessors"][accessor_index];
  EXPECT_EQ(accessor["componentType"], 5126);  // FLOAT
  const std::size_t count = accessor["count"].get<std::size_t>() * width;
  const std::string bytes = glb_view_bytes(glb, accessor["bufferView"].get<int>(),
                                           accessor.value("byteOffset", std::size_t{0}), count * 4);
  std::vector<float> out(count);
  std::memcpy(out.data(), bytes.data(), count * 4);
  return out;
}

/// The UNSIGNED_INT indices of the first primitive.
inline std::vector<std::uint32_t> glb_indices(const GlbFile& glb) {
  const auto& accessor = glb.json["accessors"][glb.json["meshes"][0]["primitives"][0]["indices"].get<int>()];
  EXPECT_EQ(accessor["componentType"], 5125);  // UNSIGNED_INT
  const std::size_t count = accessor["count"].get<std::size_t>();
  const std::string bytes = glb_view_bytes(glb, accessor["bufferView"].get<int>(),
                                           accessor.value("byteOffset", std::size_t{0}), count * 4);
  std::vector<std::uint32_t> out(count);
  std::memcpy(out.data(), bytes.data(), count * 4);
  return out;
}

}  // namespace r3m::testing
