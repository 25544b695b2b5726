// OFF (with the ST, C and N prefixes), read strictly: one header keyword,
// one counts line, then exactly one line per vertex and per face. Counts
// are checked against the bytes the file holds before anything is allocated.
#include <string>

#include "readers.h"
#include "text_scan.h"

namespace r3m::mesh_io {

namespace {

struct OffKind {
  bool texcoords = false, colors = false, normals = false;
};

// [ST][C][N]OFF; 4OFF/nOFF (other dimensions) are refused.
OffKind parse_keyword(const TextScanner& scan, std::string_view keyword) {
  OffKind kind;
  std::string_view k = keyword;
  auto take = [&k](std::string_view prefix) {
    if (k.substr(0, prefix.size()) != prefix) return false;
    k.remove_prefix(prefix.size());
    return true;
  };
  kind.texcoords = take("ST");
  kind.colors = take("C");
  kind.normals = take("N");
  if (k != "OFF") {
    scan.fail_at(keyword, "not an OFF file: the first line must be OFF, COFF, NOFF, STOFF or CNOFF (got " +
                              quote(keyword) + ")");
  }
  return kind;
}

class OffReader {
 public:
  OffReader(std::string_view text, ReadContext& ctx) : text_(text), scan_(text, ctx, '#'), ctx_(ctx) {}

  MeshSoup read() {
    if (!scan_.next_line()) ctx_.fail(0, 0, "has no OFF header line");
    const std::string_view keyword = scan_.token("the OFF keyword");
    kind_ = parse_keyword(scan_, keyword);
    if (scan_.has_token()) {
      const std::string_view next = scan_.token("a count");
      if (next == "BINARY") {
        throw UnsupportedFormatError(ctx_.where(scan_.line()) + "binary OFF is not supported; convert it to PLY");
      }
      check_no_binary(text_, ctx_, "OFF");
      counts(next);  // counts on the keyword line, as some writers do
    } else {
      check_no_binary(text_, ctx_, "OFF");
      if (!scan_.next_line()) ctx_.fail(0, 0, "truncated: the OFF file ends before its counts line");
      counts(scan_.token("the vertex count"));
    }
    check_size();
    soup_.positions.reserve(static_cast<std::size_t>(n_vertices_));
    soup_.polygon_sizes.reserve(static_cast<std::size_t>(n_faces_));
    soup_.indices.reserve(3 * static_cast<std::size_t>(n_faces_));
    for (std::int64_t i = 0; i < n_vertices_; ++i) vertex(i);
    for (std::int64_t i = 0; i < n_faces_; ++i) face(i);
    if (scan_.next_line()) ctx_.defect(scan_.line(), "data after the last OFF face", "", "ignored");
    return std::move(soup_);
  }

 private:
  // "nV nF [nE]": plain non-negative integers within the engine's limits.
  void counts(std::string_view first) {
    n_vertices_ = scan_.integer(first, 0, kMaxCount, "the vertex count");
    n_faces_ = scan_.integer(scan_.token("the face count"), 0, kMaxCount, "the face count");
    if (scan_.has_token()) scan_.integer(scan_.token("the edge count"), 0, INT64_MAX, "the edge count");
    scan_.expect_line_end("the OFF counts line");
    body_start_ = scan_.next_line_offset();
  }

  // A vertex line is at least "0 0 0\n", a face line "3 0 0 0\n".
  void check_size() const {
    const auto needed = static_cast<std::uint64_t>(n_vertices_) * 6 + static_cast<std::uint64_t>(n_faces_) * 8;
    const std::uint64_t have = text_.size() - body_start_;
    if (needed > have) {
      ctx_.fail(0, 0,
                "truncated or corrupt: the OFF header declares " + std::to_string(n_vertices_) + " vertices and " +
                    std::to_string(n_faces_) + " faces (at least " + std::to_string(needed) + " bytes), the file has " +
                    std::to_string(have) + " bytes after it");
    }
  }

  void next_record(const char* what, std::int64_t i, std::int64_t count) {
    if (!scan_.next_line()) {
      ctx_.fail(0, 0,
                "truncated: the file ends after " + std::to_string(i) + " of " + std::to_string(count) + " " + what);
    }
  }

  void skip_reals(int n, const char* what) {
    for (int k = 0; k < n; ++k) scan_.real(scan_.token(what), what);
  }

  void vertex(std::int64_t i) {
    next_record("vertices", i, n_vertices_);
    Vec3 p;
    for (int a = 0; a < 3; ++a) p[a] = scan_.coordinate(scan_.token("3 vertex coordinates"), "a vertex coordinate");
    soup_.positions.push_back(p);
    if (kind_.normals) skip_reals(3, "a vertex normal");
    if (kind_.colors) color();
    if (kind_.texcoords) skip_reals(2, "a texture coordinate");
    scan_.expect_line_end("a vertex");
  }

  // COFF colors: r g b [a], floats in [0, 1] or integers in [0, 255].
  void color() {
    Vec3 c;
    bool integers = true;
    for (int k = 0; k < 3; ++k) {
      const std::string_view t = scan_.token("a vertex color");
      integers = integers && t.find_first_of(".eE") == std::string_view::npos;
      c[k] = static_cast<float>(scan_.real(t, "a vertex color"));
    }
    if (integers) c /= 255.f;
    if (scan_.has_token()) scan_.real(scan_.token("alpha"), "a vertex color alpha");
    soup_.colors.push_back(c);
  }

  void face(std::int64_t i) {
    next_record("faces", i, n_faces_);
    const std::string_view count_token = scan_.token("a corner count");
    const std::int64_t n = scan_.integer(count_token, 0, kMaxCount, "a face's corner count");
    for (std::int64_t k = 0; k < n; ++k) {
      if (!scan_.has_token()) {
        scan_.fail_at(count_token, "the face declares " + std::to_string(n) + " corners but the line has " +
                                       std::to_string(k) + " indices");
      }
      const std::string_view t = scan_.token("a vertex index");
      const std::int64_t index = scan_.integer(t, INT64_MIN, INT64_MAX, "a vertex index");
      if (index < 0 || index >= n_vertices_) {
        scan_.fail_at<IndexRangeError>(t, "vertex index " + quote(t) + " is out of range: the file declares " +
                                              std::to_string(n_vertices_) + " vertices");
      }
      soup_.indices.push_back(index);
    }
    face_color();
    if (n < 3) {
      ctx_.defect(scan_.line(), "face with fewer than 3 corners", "", "dropped");
      soup_.indices.resize(soup_.indices.size() - static_cast<std::size_t>(n));
      return;
    }
    soup_.polygon_sizes.push_back(static_cast<std::uint32_t>(n));
  }

  // An optional face color after the indices: a colormap index, r g b, or r g b a.
  void face_color() {
    int n = 0;
    std::string_view first;
    while (scan_.has_token()) {
      const std::string_view t = scan_.token("a face color");
      if (n == 0) first = t;
      if (n == 4) scan_.fail_at(t, "a face line has its indices, then at most 4 color values");
      scan_.real(t, "a face color");
      ++n;
    }
    if (n == 2) scan_.fail_at(first, "a face color has 1, 3 or 4 values, got 2");
  }

  std::string_view text_;
  TextScanner scan_;
  ReadContext& ctx_;
  OffKind kind_;
  std::int64_t n_vertices_ = 0, n_faces_ = 0;
  std::size_t body_start_ = 0;
  MeshSoup soup_;
};

}  // namespace

MeshSoup read_off(std::string_view text, ReadContext& ctx) { return OffReader(text, ctx).read(); }

}  // namespace r3m::mesh_io
