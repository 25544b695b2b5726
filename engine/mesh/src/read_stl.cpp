// STL, ascii or binary, read strictly. Ascii: the grammar solid / facet
// normal n / outer loop / vertex x3 / endloop / endfacet / endsolid, token
// by token (keywords case-insensitive). Binary: the triangle count must
// match the file size. Corners with bit-identical coordinates are merged
// into one vertex (STL stores triangle soup; corner_merge.cpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "corner_merge.h"
#include "readers.h"
#include "text_scan.h"

namespace r3m::mesh_io {

namespace {

// merge_corners numbers corners in 32 bits (the all-ones value is its sentinel).
constexpr std::size_t kMaxCorners = 0xffffffffu;

// STL stores every corner separately: they become shared vertices here.
void merge_into(MeshSoup& soup, const std::vector<Vec3>& corners, ReadContext& ctx) {
  if (corners.size() >= kMaxCorners)
    ctx.fail(0, 0, "the STL holds " + std::to_string(corners.size() / 3) + " triangles, more than the " +
                       std::to_string(kMaxCorners / 3) + " the engine supports");
  MergedCorners merged = merge_corners(corners);
  soup.positions = std::move(merged.positions);
  soup.indices = std::move(merged.indices);
}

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
  AsciiStlReader(std::string_view text, ReadContext& ctx) : scan_(text, ctx), ctx_(ctx) {}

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
      if (!advance()) return finish();
      const std::string_view solid = scan_.token("'solid'");
      if (!same_word(solid, "solid")) scan_.fail_at(solid, "unexpected " + quote(solid) + " after 'endsolid'");
      scan_.rest();
    }
    ctx_.defect(scan_.line(), "ascii STL without 'endsolid' (truncated?)", "", "accepted");
    return finish();
  }

 private:
  MeshSoup finish() {
    merge_into(soup_, corners_, ctx_);
    return std::move(soup_);
  }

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
      corners_.push_back(triple("a vertex coordinate"));
    }
    expect(next("'endloop'"), "endloop");
    expect(next("'endfacet'"), "endfacet");
    soup_.polygon_sizes.push_back(3);
  }

  TextScanner scan_;
  ReadContext& ctx_;
  MeshSoup soup_;
  std::vector<Vec3> corners_;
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
  std::vector<Vec3> corners(3ull * n);

  for (std::uint32_t t = 0; t < n; ++t) {
    const char* record = bytes.data() + 84 + 50ull * t + 12;  // the normal is recomputed downstream
    for (int k = 0; k < 3; ++k) {
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = little_float(record + 12 * k + 4 * a);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        throw NonFiniteError(ctx.file() + "triangle " + std::to_string(t) + " corner " + std::to_string(k) +
                             " has a non-finite coordinate; fix or remove it");
      }
      corners[3ull * t + k] = p;
    }
  }
  MeshSoup soup;
  soup.polygon_sizes.assign(n, 3);
  merge_into(soup, corners, ctx);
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
