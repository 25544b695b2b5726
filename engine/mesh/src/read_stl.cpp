// STL, ascii or binary, read strictly. Ascii: the grammar solid / facet
// normal n / outer loop / vertex x3 / endloop / endfacet / endsolid, token
// by token (keywords case-insensitive). Binary: the triangle count must
// match the file size. Corners with bit-identical coordinates are merged
// into one vertex (STL stores triangle soup).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "readers.h"
#include "text_scan.h"

namespace r3m::mesh_io {

namespace {

// Merges corners by exact coordinates (-0 and 0 are the same point), in an
// open-addressing table whose slots hold the coordinates' bits and the vertex
// number: one cache line per lookup (a node-based map was 3x slower at 50 MB).
class VertexMerger {
 public:
  explicit VertexMerger(MeshSoup& soup) : soup_(soup), slots_(1024) {}

  /// `corners`: how many add() calls are coming (binary STL knows).
  void reserve(std::size_t corners) {
    soup_.indices.reserve(corners);
    std::size_t size = slots_.size();
    while (size < corners / 2) size *= 2;  // a closed mesh has about corners / 6 distinct vertices
    if (size > slots_.size()) rehash(size);
  }

  void add(Vec3 p) {
    for (int a = 0; a < 3; ++a) p[a] = p[a] == 0.f ? 0.f : p[a];
    Slot key;
    std::memcpy(key.bits, &p, sizeof key.bits);
    if (2 * (soup_.positions.size() + 1) > slots_.size()) rehash(2 * slots_.size());
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = hash(key) & mask;; s = (s + 1) & mask) {
      Slot& slot = slots_[s];
      if (slot.vertex == kEmpty) {
        key.vertex = static_cast<std::uint32_t>(soup_.positions.size());
        slot = key;
        soup_.positions.push_back(p);
        soup_.indices.push_back(key.vertex);
        return;
      }
      if (slot.bits[0] == key.bits[0] && slot.bits[1] == key.bits[1] && slot.bits[2] == key.bits[2]) {
        soup_.indices.push_back(slot.vertex);
        return;
      }
    }
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  struct Slot {
    std::uint32_t bits[3] = {0, 0, 0};
    std::uint32_t vertex = kEmpty;
  };

  static std::size_t hash(const Slot& k) {
    std::uint64_t h =
        k.bits[0] * 0x9E3779B97F4A7C15ull ^ k.bits[1] * 0xC2B2AE3D27D4EB4Full ^ k.bits[2] * 0x165667B19E3779F9ull;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    return static_cast<std::size_t>(h ^ (h >> 33));
  }

  void rehash(std::size_t size) {
    std::vector<Slot> old(size);
    old.swap(slots_);
    const std::size_t mask = size - 1;
    for (const Slot& slot : old) {
      if (slot.vertex == kEmpty) continue;
      std::size_t s = hash(slot) & mask;
      while (slots_[s].vertex != kEmpty) s = (s + 1) & mask;
      slots_[s] = slot;
    }
  }

  MeshSoup& soup_;
  std::vector<Slot> slots_;  // size a power of two, at most half full
};

bool same_word(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == y;
         });
}

// ---------------------------------------------------------------------------
// ASCII
// ---------------------------------------------------------------------------

class AsciiStlReader {
 public:
  AsciiStlReader(std::string_view text, ReadContext& ctx) : scan_(text, ctx), ctx_(ctx), merger_(soup_) {}

  MeshSoup read() {
    expect(next("'solid'"), "solid");
    scan_.rest();  // the solid's name
    while (advance()) {
      const std::string_view word = scan_.token("'facet' or 'endsolid'");
      if (!same_word(word, "endsolid")) {
        expect(word, "facet");
        facet();
        continue;
      }
      scan_.rest();
      if (!advance()) return std::move(soup_);
      const std::string_view solid = scan_.token("'solid'");
      if (!same_word(solid, "solid")) scan_.fail_at(solid, "unexpected " + quote(solid) + " after 'endsolid'");
      scan_.rest();
    }
    ctx_.defect(scan_.line(), "ascii STL without 'endsolid' (truncated?)", "", "accepted");
    return std::move(soup_);
  }

 private:
  // Moves to the next token, crossing line ends; false at the end of the text.
  bool advance() {
    while (!scan_.has_token()) {
      if (!scan_.next_line()) return false;
    }
    return true;
  }

  std::string_view next(const char* what) {
    if (!advance())
      ctx_.fail(scan_.line(), 0, std::string("truncated: the ascii STL ends where ") + what + " was expected");
    return scan_.token(what);
  }

  void expect(std::string_view word, const char* keyword) {
    if (!same_word(word, keyword)) {
      scan_.fail_at(word, std::string("expected '") + keyword + "' in the ascii STL, got " + quote(word));
    }
  }

  Vec3 triple(const char* what) {
    Vec3 v;
    for (int a = 0; a < 3; ++a) v[a] = scan_.coordinate(next(what), what);
    return v;
  }

  void facet() {
    expect(next("'normal'"), "normal");
    triple("a facet normal component");
    expect(next("'outer'"), "outer");
    expect(next("'loop'"), "loop");
    for (int k = 0; k < 3; ++k) {
      expect(next("'vertex'"), "vertex");
      merger_.add(triple("a vertex coordinate"));
    }
    expect(next("'endloop'"), "endloop");
    expect(next("'endfacet'"), "endfacet");
    soup_.polygon_sizes.push_back(3);
  }

  TextScanner scan_;
  ReadContext& ctx_;
  MeshSoup soup_;
  VertexMerger merger_;
};

// ---------------------------------------------------------------------------
// Binary: 80-byte header, uint32 count, 50 bytes per triangle (little endian)
// ---------------------------------------------------------------------------

float little_float(const char* p) {
  std::uint32_t bits = 0;
  for (int k = 3; k >= 0; --k) bits = (bits << 8) | static_cast<unsigned char>(p[k]);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

MeshSoup read_binary_stl(std::string_view bytes, ReadContext& ctx) {
  if (bytes.size() < 84)
    ctx.fail(0, 0, "truncated: a binary STL needs at least 84 bytes, the file has " + std::to_string(bytes.size()));
  std::uint32_t n = 0;
  for (int k = 3; k >= 0; --k) n = (n << 8) | static_cast<unsigned char>(bytes[80 + k]);
  const std::uint64_t needed = 84 + 50ull * n;
  if (bytes.size() < needed) {
    ctx.fail(0, 0,
             "truncated or corrupt: a binary STL declaring " + std::to_string(n) + " triangles needs " +
                 std::to_string(needed) + " bytes, the file has " + std::to_string(bytes.size()));
  }
  if (bytes.size() > needed) {
    ctx.defect(0, "bytes after the last binary STL triangle", " (" + std::to_string(bytes.size() - needed) + " bytes)",
               "ignored");
  }
  MeshSoup soup;
  VertexMerger merger(soup);
  merger.reserve(3ull * n);
  soup.polygon_sizes.assign(n, 3);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* record = bytes.data() + 84 + 50ull * t + 12;  // the normal is recomputed downstream
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = little_float(record + 12 * k + 4 * a);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        throw NonFiniteError(ctx.file() + "triangle " + std::to_string(t) + " corner " + std::to_string(k) +
                             " has a non-finite coordinate; fix or remove it");
      }
      merger.add(p);
    }
  }
  return soup;
}

}  // namespace

MeshSoup read_stl(std::string_view bytes, ReadContext& ctx) {
  // Binary headers may begin with "solid" too; ascii STL never holds a NUL byte.
  const bool ascii = same_word(bytes.substr(0, 5), "solid") && bytes.find('\0') == std::string_view::npos;
  if (ascii) return AsciiStlReader(bytes, ctx).read();
  return read_binary_stl(bytes, ctx);
}

}  // namespace r3m::mesh_io
