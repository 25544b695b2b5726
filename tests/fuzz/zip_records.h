#pragma once
// "Record mode" for the harnesses over zip archives. Raw bytes almost never
// get past the CRC check, so an input may instead list the records of an
// archive, which the harness zips with libtorch's own writer (valid CRCs):
//
//   "R3MZIP\n" { name '\n' flags:u8 size:u32le bytes[size] }*
//
// flags bit 0 deflates the record. A truncated size takes what is left; a
// repeated name keeps the first record.
#include <caffe2/serialize/inline_container.h>

#include "fuzz_util.h"

#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace r3m::fuzz {

struct ZipRecord {
  std::string name;
  bool deflate = false;
  std::string bytes;
};

inline constexpr std::string_view kRecordMagic = "R3MZIP\n";

/// The records of a record-mode input; false when `input` is not one.
inline bool parse_records(std::string_view input, std::vector<ZipRecord>& out) {
  if (input.substr(0, kRecordMagic.size()) != kRecordMagic) return false;
  input.remove_prefix(kRecordMagic.size());
  std::set<std::string> seen;
  while (!input.empty()) {
    const size_t newline = input.find('\n');
    if (newline == std::string_view::npos || input.size() < newline + 6) break;
    ZipRecord r;
    r.name = std::string(input.substr(0, newline));
    r.deflate = (static_cast<unsigned char>(input[newline + 1]) & 1) != 0;
    uint32_t size = 0;
    for (int i = 0; i < 4; ++i) size |= static_cast<uint32_t>(static_cast<unsigned char>(input[newline + 2 + i])) << (8 * i);
    input.remove_prefix(newline + 6);
    r.bytes = std::string(input.substr(0, size));
    input.remove_prefix(std::min<size_t>(size, input.size()));
    if (!r.name.empty() && seen.insert(r.name).second) out.push_back(std::move(r));
  }
  return true;
}

/// The record-mode input that lists `records` (what the seed generator writes).
inline std::string encode_records(const std::vector<ZipRecord>& records) {
  std::string out(kRecordMagic);
  for (const ZipRecord& r : records) {
    out += r.name + '\n';
    out.push_back(r.deflate ? 1 : 0);
    const auto size = static_cast<uint32_t>(r.bytes.size());
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((size >> (8 * i)) & 0xFF));
    out += r.bytes;
  }
  return out;
}

/// Zips `records` into `path` with PyTorchStreamWriter (which adds its own
/// version record); false when the writer refuses them (a harness input
/// that is not usable, not a finding).
inline bool write_zip(const std::string& path, const std::vector<ZipRecord>& records) {
  try {
    caffe2::serialize::PyTorchStreamWriter writer(path);
    for (const ZipRecord& r : records) {
      if (r.name == "version") continue;  // the writer's own (".data/version", which readers prefer, is fuzzed)
      writer.writeRecord(r.name, r.bytes.data(), r.bytes.size(), r.deflate);
    }
    writer.writeEndOfFile();
    return true;
  } catch (const c10::Error&) {
    return false;
  }
}

/// Writes a harness input to `file` as an archive: record mode zips the
/// records it lists, anything else is written as it is. False for an input
/// that is not usable (keep it out of the corpus).
inline bool write_archive_input(const ScratchFile& file, std::string_view bytes) {
  std::vector<ZipRecord> records;
  if (!parse_records(bytes, records)) {
    file.write(bytes);
    return true;
  }
  return write_zip(file.path().string(), records);
}

/// The records of an archive on disk, names without the archive folder.
inline std::vector<ZipRecord> read_zip(const std::string& path) {
  caffe2::serialize::PyTorchStreamReader reader(path);
  std::vector<ZipRecord> out;
  for (const std::string& name : reader.getAllRecords()) {
    auto [data, size] = reader.getRecord(name);
    out.push_back({name, false, std::string(static_cast<const char*>(data.get()), size)});
  }
  return out;
}

}  // namespace r3m::fuzz
