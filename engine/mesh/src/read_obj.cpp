// Wavefront OBJ, read strictly: every directive known, every number whole,
// every index in range. Materials are never opened (mtllib is a name only).
#include <array>
#include <string>

#include "readers.h"
#include "text_scan.h"

namespace r3m::mesh_io {

namespace {

// Directives that carry nothing the engine uses but are valid OBJ.
bool is_ignored_directive(std::string_view d) {
  static constexpr std::array<std::string_view, 13> kIgnored = {
      "o",   "g",          "s",         "mtllib", "usemtl",   "usemap",  "maplib",
      "lod", "shadow_obj", "trace_obj", "bevel",  "c_interp", "d_interp"};
  for (std::string_view known : kIgnored) {
    if (d == known) return true;
  }
  return false;
}

// The largest positive index of one kind (v, vt or vn) and where it was, for
// the range check once every element is known (OBJ allows forward references).
struct IndexUse {
  std::int64_t max = 0;
  std::size_t line = 0, column = 0;
  void note(std::int64_t one_based, std::size_t l, std::size_t c) {
    if (one_based > max) *this = {one_based, l, c};
  }
};

class ObjReader {
 public:
  ObjReader(std::string_view text, ReadContext& ctx) : scan_(text, ctx, '#'), ctx_(ctx) {}

  MeshSoup read() {
    while (scan_.next_line()) directive(scan_.token("a directive"));
    check_forward_indices();
    finish_colors();
    if (soup_.positions.empty() && soup_.polygon_sizes.empty()) {
      ctx_.fail(0, 0, "has no OBJ vertex or face lines: not an OBJ mesh");
    }
    return std::move(soup_);
  }

 private:
  void directive(std::string_view d) {
    if (d == "v") return vertex();
    if (d == "vt") return numbers(1, 3, "a texture coordinate", vt_count_);
    if (d == "vn") return numbers(3, 3, "a normal", vn_count_);
    if (d == "vp") return numbers(1, 3, "a parameter-space vertex", vp_count_);
    if (d == "f") return face();
    if (d == "l" || d == "p") return element_refs(d == "l" ? "a line element" : "a point element");
    if (is_ignored_directive(d)) {
      scan_.rest();
      return;
    }
    ctx_.defect(scan_.line(), "unknown OBJ directive", " " + quote(d) + " (is this an OBJ mesh?)", "skipped");
    scan_.rest();
  }

  // v x y z [w] or v x y z r g b (vertex colors).
  void vertex() {
    Vec3 p;
    for (int axis = 0; axis < 3; ++axis)
      p[axis] = scan_.coordinate(scan_.token("3 vertex coordinates"), "a vertex coordinate");
    soup_.positions.push_back(p);
    std::array<float, 4> extra{};
    int n_extra = 0;
    while (scan_.has_token()) {
      const std::string_view t = scan_.token("a value");
      if (n_extra == 3)
        scan_.fail_at(t, "a vertex line has 3 coordinates, then an optional w or r g b; got more values");
      extra[n_extra++] = scan_.coordinate(t, "a vertex color or w");
    }
    if (n_extra == 2)
      ctx_.fail(scan_.line(), 0, "a vertex line has 3 coordinates, then an optional w or r g b; got 5 values");
    if (n_extra == 3) {
      colors_.resize(soup_.positions.size() - 1, Vec3(0.5f, 0.5f, 0.5f));
      colors_.push_back(Vec3(extra[0], extra[1], extra[2]));
      ++colored_;
    }
  }

  void numbers(int min, int max, const char* what, std::int64_t& count) {
    int n = 0;
    while (scan_.has_token()) {
      const std::string_view t = scan_.token("a number");
      if (n == max) scan_.fail_at(t, std::string(what) + " has at most " + std::to_string(max) + " values");
      scan_.real(t, what);
      ++n;
    }
    if (n < min) ctx_.fail(scan_.line(), 0, std::string(what) + " needs at least " + std::to_string(min) + " values");
    ++count;
  }

  // One index: 1-based, or negative (relative to the elements read so far).
  std::int64_t index(std::string_view t, std::int64_t so_far, IndexUse& use, const char* what) {
    const std::int64_t i = scan_.integer(t, INT64_MIN + 1, INT64_MAX, what);
    if (i == 0)
      scan_.fail_at<IndexRangeError>(t, std::string(what) + " 0: OBJ indices start at 1 (or count back from -1)");
    if (i > 0) {
      use.note(i, scan_.line(), scan_.column(t));
      return i - 1;
    }
    if (-i > so_far) {
      scan_.fail_at<IndexRangeError>(t, std::string(what) + " " + quote(t) + " reaches before the first element (" +
                                            std::to_string(so_far) + " so far)");
    }
    return so_far + i;
  }

  // A corner: v, v/vt, v//vn or v/vt/vn; returns the 0-based vertex.
  std::int64_t corner(std::string_view t) {
    const auto slash = t.find('/');
    const std::int64_t v =
        index(t.substr(0, slash), static_cast<std::int64_t>(soup_.positions.size()), v_use_, "a vertex index");
    if (slash == std::string_view::npos) return v;
    std::string_view rest = t.substr(slash + 1);
    const auto slash2 = rest.find('/');
    const std::string_view vt = rest.substr(0, slash2);
    if (!vt.empty()) index(vt, vt_count_, vt_use_, "a texture index");
    if (slash2 != std::string_view::npos) {
      const std::string_view vn = rest.substr(slash2 + 1);
      if (vn.empty() && vt.empty()) scan_.fail_at(t, "a face corner 'v//' needs a normal index");
      if (!vn.empty()) index(vn, vn_count_, vn_use_, "a normal index");
    }
    return v;
  }

  void face() {
    const std::size_t first = soup_.indices.size();
    while (scan_.has_token()) soup_.indices.push_back(corner(scan_.token("a face corner")));
    const std::size_t corners = soup_.indices.size() - first;
    if (corners < 3) {
      ctx_.defect(scan_.line(), "face with fewer than 3 corners", "", "dropped");
      soup_.indices.resize(first);
      return;
    }
    soup_.polygon_sizes.push_back(static_cast<std::uint32_t>(corners));
  }

  void element_refs(const char* what) {
    int n = 0;
    for (; scan_.has_token(); ++n) corner(scan_.token("an index"));
    if (n == 0) ctx_.fail(scan_.line(), 0, std::string(what) + " needs at least one index");
  }

  void check_forward_indices() const {
    check_use(v_use_, static_cast<std::int64_t>(soup_.positions.size()), "vertex", "vertices");
    check_use(vt_use_, vt_count_, "texture coordinate", "texture coordinates");
    check_use(vn_use_, vn_count_, "normal", "normals");
  }

  void check_use(const IndexUse& use, std::int64_t count, const char* one, const char* many) const {
    if (use.max <= count) return;
    ctx_.fail<IndexRangeError>(use.line, use.column,
                               std::string("index ") + std::to_string(use.max) + " refers to " + one + " " +
                                   std::to_string(use.max - 1) + " (0-based) but the file has only " +
                                   std::to_string(count) + " " + many);
  }

  // Colors count only when every vertex has them; otherwise say so.
  void finish_colors() {
    if (colored_ == 0) return;
    if (colored_ == soup_.positions.size()) {
      soup_.colors = std::move(colors_);
      return;
    }
    soup_.warnings.push_back("vertex colors ignored: only " + std::to_string(colored_) + " of " +
                             std::to_string(soup_.positions.size()) + " vertices have them");
  }

  TextScanner scan_;
  ReadContext& ctx_;
  MeshSoup soup_;
  std::vector<Vec3> colors_;
  std::size_t colored_ = 0;
  std::int64_t vt_count_ = 0, vn_count_ = 0, vp_count_ = 0;
  IndexUse v_use_, vt_use_, vn_use_;
};

}  // namespace

MeshSoup read_obj(std::string_view text, ReadContext& ctx) {
  check_no_binary(text, ctx, "OBJ");
  return ObjReader(text, ctx).read();
}

}  // namespace r3m::mesh_io
