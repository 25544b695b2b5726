// Zip layout (APPNOTE.TXT): local headers and data, then the central
// directory, then (zip64) the zip64 end record and its locator, then the end
// of central directory record. Only the parts PyTorchStreamWriter writes are
// understood; everything is bounds-checked against the file size first.
#include "r3m/core/zip_check.h"

#include <zlib.h>

#include <algorithm>
#include <fstream>
#include <vector>

#include "r3m/core/errors.h"

namespace r3m {

namespace {

constexpr std::uint32_t kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::uint64_t kEndSize = 22, kZip64LocatorSize = 20, kZip64EndSize = 56, kCentralSize = 46, kLocalSize = 30;

std::uint64_t le(const unsigned char* p, int n) {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

class Archive {
 public:
  explicit Archive(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw FileAccessError("cannot open '" + path.string() + "' for reading");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError("'" + path_.string() + "' is damaged: " + what);
  }
  std::uint64_t size() const { return size_; }

  // n bytes at `offset`, which must lie inside the file.
  std::vector<unsigned char> read(std::uint64_t offset, std::uint64_t n, const char* what) {
    if (offset > size_ || n > size_ - offset) fail(std::string(what) + " lies past the end of the file (truncated?)");
    std::vector<unsigned char> bytes(n);
    in_.seekg(static_cast<std::streamoff>(offset));
    in_.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(n));
    if (!in_) fail(std::string("reading ") + what + " failed");
    return bytes;
  }

  // Calls `use` with the n bytes at `offset`, in bounded chunks.
  template <typename Use>
  void stream(std::uint64_t offset, std::uint64_t n, Use&& use) {
    std::vector<char> buffer(std::min<std::uint64_t>(n, 1 << 20));
    in_.seekg(static_cast<std::streamoff>(offset));
    while (n > 0) {
      const auto chunk = static_cast<std::streamsize>(std::min<std::uint64_t>(n, buffer.size()));
      in_.read(buffer.data(), chunk);
      if (!in_) fail("reading record data failed");
      use(reinterpret_cast<const Bytef*>(buffer.data()), static_cast<uInt>(chunk));
      n -= static_cast<std::uint64_t>(chunk);
    }
  }

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

struct Directory {
  std::uint64_t entries = 0, offset = 0, size = 0;
};

// The end record is the last 22 bytes unless a comment (<= 64 KiB) follows it.
Directory find_directory(Archive& zip) {
  if (zip.size() < kEndSize) zip.fail("too short to be a zip archive");
  const std::uint64_t tail = std::min<std::uint64_t>(zip.size(), kEndSize + 0xFFFF);
  const std::vector<unsigned char> t = zip.read(zip.size() - tail, tail, "the end record");
  std::uint64_t at = tail - kEndSize + 1;
  do {
    --at;
  } while (at > 0 && le(&t[at], 4) != kEndSignature);
  if (le(&t[at], 4) != kEndSignature) zip.fail("no zip end-of-directory record (not a zip archive, or truncated)");
  const unsigned char* end = &t[at];
  Directory d{le(end + 10, 2), le(end + 16, 4), le(end + 12, 4)};
  if (d.entries == 0xFFFF || d.offset == 0xFFFFFFFF || d.size == 0xFFFFFFFF) {
    const std::uint64_t end_offset = zip.size() - tail + at;
    if (end_offset < kZip64LocatorSize) zip.fail("zip64 locator missing");
    const auto loc = zip.read(end_offset - kZip64LocatorSize, kZip64LocatorSize, "the zip64 locator");
    if (le(loc.data(), 4) != kZip64LocatorSignature) zip.fail("zip64 locator missing");
    const auto z = zip.read(le(&loc[8], 8), kZip64EndSize, "the zip64 end record");
    if (le(z.data(), 4) != kZip64EndSignature) zip.fail("bad zip64 end record");
    d = {le(&z[32], 8), le(&z[48], 8), le(&z[40], 8)};
  }
  if (d.offset > zip.size() || d.size > zip.size() - d.offset) zip.fail("central directory lies past the end");
  if (d.entries > d.size / kCentralSize) zip.fail("central directory declares more records than it holds");
  return d;
}

struct Entry {
  std::string name;
  std::uint32_t crc = 0;
  std::uint64_t method = 0, compressed = 0, uncompressed = 0, local_offset = 0;
};

// Sizes and offset saturated at 0xFFFFFFFF are in the zip64 extra field (id 1).
void read_zip64_extra(const unsigned char* extra, std::uint64_t n, Entry& e, Archive& zip) {
  for (std::uint64_t at = 0; at + 4 <= n;) {
    const std::uint64_t id = le(extra + at, 2), len = le(extra + at + 2, 2);
    if (at + 4 + len > n) zip.fail("record " + e.name + " has a malformed extra field");
    if (id == 1) {
      std::uint64_t field = at + 4;
      for (std::uint64_t* value : {&e.uncompressed, &e.compressed, &e.local_offset}) {
        if (*value != 0xFFFFFFFF) continue;
        if (field + 8 > at + 4 + len) zip.fail("record " + e.name + " has a short zip64 field");
        *value = le(extra + field, 8);
        field += 8;
      }
    }
    at += 4 + len;
  }
}

bool plain_relative(const std::string& name) {
  if (name.empty() || name[0] == '/' || name.find('\\') != std::string::npos) return false;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t slash = std::min(name.find('/', start), name.size());
    if (name.compare(start, slash - start, "..") == 0 && slash - start == 2) return false;
    start = slash + 1;
  }
  return name.find('\0') == std::string::npos;
}

std::vector<Entry> read_directory(Archive& zip, const Directory& d) {
  const std::vector<unsigned char> cd = zip.read(d.offset, d.size, "the central directory");
  std::vector<Entry> entries;
  std::uint64_t at = 0;
  for (std::uint64_t i = 0; i < d.entries; ++i) {
    if (at + kCentralSize > cd.size() || le(&cd[at], 4) != kCentralSignature) zip.fail("central directory is corrupt");
    const unsigned char* h = &cd[at];
    const std::uint64_t name_len = le(h + 28, 2), extra_len = le(h + 30, 2), comment_len = le(h + 32, 2);
    if (at + kCentralSize + name_len + extra_len + comment_len > cd.size()) zip.fail("central directory is corrupt");
    Entry e;
    e.name.assign(reinterpret_cast<const char*>(h + kCentralSize), name_len);
    e.method = le(h + 10, 2);
    e.crc = static_cast<std::uint32_t>(le(h + 16, 4));
    e.compressed = le(h + 20, 4);
    e.uncompressed = le(h + 24, 4);
    e.local_offset = le(h + 42, 4);
    read_zip64_extra(h + kCentralSize + name_len, extra_len, e, zip);
    if (!plain_relative(e.name)) zip.fail("record name '" + e.name + "' is not a plain relative path (refused)");
    entries.push_back(std::move(e));
    at += kCentralSize + name_len + extra_len + comment_len;
  }
  return entries;
}

std::uint32_t stored_crc(Archive& zip, std::uint64_t data, const Entry& e) {
  uLong crc = crc32(0L, Z_NULL, 0);
  zip.stream(data, e.compressed, [&crc](const Bytef* bytes, uInt n) { crc = crc32(crc, bytes, n); });
  return static_cast<std::uint32_t>(crc);
}

// Deflated records (TorchScript's code/ files): inflated in chunks into a
// scratch buffer for the CRC, never past the declared size (no zip bombs).
std::uint32_t deflated_crc(Archive& zip, std::uint64_t data, const Entry& e) {
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) zip.fail("cannot start inflating record " + e.name);
  std::vector<Bytef> out(1 << 16);
  uLong crc = crc32(0L, Z_NULL, 0);
  std::uint64_t produced = 0;
  int status = Z_OK;
  zip.stream(data, e.compressed, [&](const Bytef* bytes, uInt n) {
    z.next_in = const_cast<Bytef*>(bytes);
    z.avail_in = n;
    while (z.avail_in > 0 && status == Z_OK) {
      z.next_out = out.data();
      z.avail_out = static_cast<uInt>(out.size());
      status = inflate(&z, Z_NO_FLUSH);
      const std::uint64_t got = out.size() - z.avail_out;
      produced += got;
      if (produced > e.uncompressed) break;
      crc = crc32(crc, out.data(), static_cast<uInt>(got));
    }
  });
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != e.uncompressed)
    zip.fail("record " + e.name + " does not inflate to its declared " + std::to_string(e.uncompressed) + " bytes");
  return static_cast<std::uint32_t>(crc);
}

void check_entry(Archive& zip, const Entry& e, std::uint64_t directory_offset) {
  if ((e.method != 0 && e.method != 8) || (e.method == 0 && e.compressed != e.uncompressed))
    zip.fail("record " + e.name + " uses zip method " + std::to_string(e.method) +
             ", which torch never writes; re-save the file with torch");
  const auto local = zip.read(e.local_offset, kLocalSize, "a record header");
  if (le(local.data(), 4) != kLocalSignature) zip.fail("record " + e.name + " has no local header");
  const std::uint64_t data = e.local_offset + kLocalSize + le(&local[26], 2) + le(&local[28], 2);
  if (data > directory_offset || e.compressed > directory_offset - data)
    zip.fail("record " + e.name + " declares " + std::to_string(e.compressed) +
             " bytes, more than the file holds (truncated?)");
  const std::uint32_t crc = e.method == 0 ? stored_crc(zip, data, e) : deflated_crc(zip, data, e);
  if (crc != e.crc) zip.fail("record " + e.name + " fails its CRC check (corrupted bytes)");
}

}  // namespace

ZipCheck verify_zip_archive(const std::filesystem::path& path) {
  Archive zip(path);
  const Directory directory = find_directory(zip);
  ZipCheck check;
  for (const Entry& e : read_directory(zip, directory)) {
    check_entry(zip, e, directory.offset);
    ++check.records;
    check.bytes += e.compressed;
  }
  return check;
}

}  // namespace r3m
