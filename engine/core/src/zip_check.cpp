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
#include "r3m/core/printable.h"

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
    if (!in_) throw FileAccessError("cannot open '" + printable(path.string()) + "' for reading");
    in_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(in_.tellg());
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError("'" + printable(path_.string()) + "' is damaged: " + what);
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

// A record name as messages show it: the name is the file's, any bytes.
std::string shown(const Entry& e) { return printable(e.name, 120); }

// Sizes and offset saturated at 0xFFFFFFFF are in the zip64 extra field (id 1).
void read_zip64_extra(const unsigned char* extra, std::uint64_t n, Entry& e, Archive& zip) {
  for (std::uint64_t at = 0; at + 4 <= n;) {
    const std::uint64_t id = le(extra + at, 2), len = le(extra + at + 2, 2);
    if (at + 4 + len > n) zip.fail("record " + shown(e) + " has a malformed extra field");
    if (id == 1) {
      std::uint64_t field = at + 4;
      for (std::uint64_t* value : {&e.uncompressed, &e.compressed, &e.local_offset}) {
        if (*value != 0xFFFFFFFF) continue;
        if (field + 8 > at + 4 + len) zip.fail("record " + shown(e) + " has a short zip64 field");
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
    if (!plain_relative(e.name)) zip.fail("record name '" + shown(e) + "' is not a plain relative path (refused)");
    entries.push_back(std::move(e));
    at += kCentralSize + name_len + extra_len + comment_len;
  }
  return entries;
}

// `keep`, when given, receives the record's (inflated) bytes.
std::uint32_t stored_crc(Archive& zip, std::uint64_t data, const Entry& e, std::string* keep) {
  uLong crc = crc32(0L, Z_NULL, 0);
  zip.stream(data, e.compressed, [&](const Bytef* bytes, uInt n) {
    crc = crc32(crc, bytes, n);
    if (keep) keep->append(reinterpret_cast<const char*>(bytes), n);
  });
  return static_cast<std::uint32_t>(crc);
}

// Deflated records (TorchScript's code/ files): inflated in chunks into a
// scratch buffer for the CRC, never past the declared size (no zip bombs).
std::uint32_t deflated_crc(Archive& zip, std::uint64_t data, const Entry& e, std::string* keep) {
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) zip.fail("cannot start inflating record " + shown(e));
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
      if (keep) keep->append(reinterpret_cast<const char*>(out.data()), got);
    }
  });
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != e.uncompressed)
    zip.fail("record " + shown(e) + " does not inflate to its declared " + std::to_string(e.uncompressed) + " bytes");
  return static_cast<std::uint32_t>(crc);
}

// The pickles libtorch's own Unpickler reads (TorchScript and checkpoint
// archives: data.pkl, constants.pkl, code/*.debug_pkl). It reserves what a
// length-prefixed opcode declares before reading it (a 4-byte length of 2^31
// is a 2 GiB allocation) and grows its memo to any LONG_BINPUT index (2^32
// entries of 16 bytes), so both are checked here first, in the order it reads
// them. Scanning stops where it would stop: STOP or an opcode it does not know.
bool is_pickle(const std::string& name) {
  auto ends_with = [&name](const char* tail) {
    const std::string t(tail);
    return name.size() >= t.size() && name.compare(name.size() - t.size(), t.size(), t) == 0;
  };
  return ends_with(".pkl") || ends_with(".debug_pkl");
}

void check_pickle(Archive& zip, const Entry& e, const std::string& p) {
  std::uint64_t at = 0, memo = 0;
  auto fail = [&](const std::string& what) {
    zip.fail("record " + shown(e) + " is a damaged pickle: " + what + " at byte " + std::to_string(at));
  };
  auto arg = [&](int n) -> std::uint64_t {  // a little-endian argument of n bytes
    if (static_cast<std::uint64_t>(n) > p.size() - at) fail("it ends inside an opcode's argument");
    const std::uint64_t v = le(reinterpret_cast<const unsigned char*>(p.data() + at), n);
    at += static_cast<std::uint64_t>(n);
    return v;
  };
  auto payload = [&](int length_bytes) {  // a length, then that many bytes
    const std::uint64_t n = arg(length_bytes);
    if (n > p.size() - at)
      fail("an item declares " + std::to_string(n) + " bytes where " + std::to_string(p.size() - at) + " are left");
    at += n;
  };
  auto put = [&](std::uint64_t id) {  // picklers number memo entries 0, 1, 2, ...
    if (id > memo) fail("memo index " + std::to_string(id) + " skips ahead of the " + std::to_string(memo) + " stored");
    if (id == memo) ++memo;
  };
  auto line = [&]() {
    const std::size_t end = p.find('\n', at);
    if (end == std::string::npos) return false;
    at = end + 1;
    return true;
  };
  while (at < p.size()) {
    const auto op = static_cast<unsigned char>(p[at++]);
    switch (op) {
      case '.': return;                                                  // STOP
      case 0x80: case 'K': case 'h': case 0x82: arg(1); break;           // PROTO, BININT1, BINGET, EXT1
      case 'M': case 0x83: arg(2); break;                                // BININT2, EXT2
      case 'J': case 'j': case 0x84: arg(4); break;                      // BININT, LONG_BINGET, EXT4
      case 'G': case 0x95: arg(8); break;                                // BINFLOAT, FRAME
      case 'q': put(arg(1)); break;                                      // BINPUT
      case 'r': put(arg(4)); break;                                      // LONG_BINPUT
      case 0x94: ++memo; break;                                          // MEMOIZE
      case 0x8c: case 'U': case 'C': case 0x8a: payload(1); break;       // SHORT_BIN{UNICODE,STRING,BYTES}, LONG1
      case 'X': case 'T': case 'B': case 0x8b: payload(4); break;        // BINUNICODE, BINSTRING, BINBYTES, LONG4
      case 0x8d: case 0x8e: case 0x96: payload(8); break;                // BINUNICODE8, BINBYTES8, BYTEARRAY8
      case 'c': case 'i':                                                // GLOBAL, INST: two lines
        if (!line() || !line()) return;
        break;
      case 'I': case 'L': case 'F': case 'S': case 'V': case 'P': case 'g': case 'p':  // text arguments
        if (!line()) return;
        break;
      case '(': case ')': case ']': case '}': case 'N': case 0x88: case 0x89: case 't': case 'l': case 'd':
      case 'a': case 'e': case 's': case 'u': case 'R': case 'Q': case 'b': case 'o': case '0': case '1': case '2':
      case 0x85: case 0x86: case 0x87: case 0x81: case 0x92: case 0x93: case 0x8f: case 0x90: case 0x91:
      case 0x97: case 0x98:
        break;                                                           // no argument
      default: return;                                                   // unknown: the reader stops here too
    }
  }
}

void check_entry(Archive& zip, const Entry& e, std::uint64_t directory_offset) {
  if ((e.method != 0 && e.method != 8) || (e.method == 0 && e.compressed != e.uncompressed))
    zip.fail("record " + shown(e) + " uses zip method " + std::to_string(e.method) +
             ", which torch never writes; re-save the file with torch");
  const auto local = zip.read(e.local_offset, kLocalSize, "a record header");
  if (le(local.data(), 4) != kLocalSignature) zip.fail("record " + shown(e) + " has no local header");
  const std::uint64_t data = e.local_offset + kLocalSize + le(&local[26], 2) + le(&local[28], 2);
  if (data > directory_offset || e.compressed > directory_offset - data)
    zip.fail("record " + shown(e) + " declares " + std::to_string(e.compressed) +
             " bytes, more than the file holds (truncated?)");
  std::string pickle;
  std::string* keep = is_pickle(e.name) ? &pickle : nullptr;
  const std::uint32_t crc = e.method == 0 ? stored_crc(zip, data, e, keep) : deflated_crc(zip, data, e, keep);
  if (crc != e.crc) zip.fail("record " + shown(e) + " fails its CRC check (corrupted bytes)");
  if (keep) check_pickle(zip, e, pickle);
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
