// PLY (ascii, binary little and big endian), read strictly: the header
// grammar is checked line by line (each element and property declared once,
// counts plain integers in range), the declared body must fit in the bytes
// the file holds before anything is allocated, and the body must match the
// header exactly (token counts per line for ascii, byte counts for binary).
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "readers.h"
#include "text_scan.h"

namespace r3m::mesh_io {

namespace {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct TypeInfo {
  std::string_view name, alias;
  PlyType type;
  std::size_t size;
  std::int64_t lo, hi;  // integer range (unused for floats)
};

constexpr TypeInfo kTypes[] = {
    {"char", "int8", PlyType::Int8, 1, -128, 127},
    {"uchar", "uint8", PlyType::UInt8, 1, 0, 255},
    {"short", "int16", PlyType::Int16, 2, -32768, 32767},
    {"ushort", "uint16", PlyType::UInt16, 2, 0, 65535},
    {"int", "int32", PlyType::Int32, 4, INT32_MIN, INT32_MAX},
    {"uint", "uint32", PlyType::UInt32, 4, 0, UINT32_MAX},
    {"float", "float32", PlyType::Float32, 4, 0, 0},
    {"double", "float64", PlyType::Float64, 8, 0, 0},
};

const TypeInfo& info(PlyType t) { return kTypes[static_cast<int>(t)]; }
bool is_integral(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;  // the item type for a list
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

struct PlyHeader {
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0, body_first_line = 0;
};

// ---------------------------------------------------------------------------
// Header
// ---------------------------------------------------------------------------

class HeaderParser {
 public:
  HeaderParser(std::string_view bytes, ReadContext& ctx) : scan_(bytes, ctx), ctx_(ctx) {}

  PlyHeader parse() {
    if (!scan_.next_line() || scan_.line() != 1 || scan_.rest() != "ply") {
      ctx_.fail(1, 0, "not a PLY file: the first line must be 'ply'");
    }
    while (scan_.next_line()) {
      const std::string_view keyword = scan_.token("a header keyword");
      if (keyword == "end_header") {
        scan_.expect_line_end("'end_header'");
        if (!header_.format) ctx_.fail(scan_.line(), 0, "the PLY header has no 'format' line");
        header_.body_offset = scan_.next_line_offset();
        header_.body_first_line = scan_.line() + 1;
        return std::move(header_);
      }
      line(keyword);
    }
    ctx_.fail(0, 0, "the PLY header has no 'end_header' line (truncated, or not a PLY file)");
  }

 private:
  void line(std::string_view keyword) {
    if (keyword == "comment" || keyword == "obj_info") {
      scan_.rest();
    } else if (keyword == "format") {
      format(keyword);
    } else if (keyword == "element") {
      element();
    } else if (keyword == "property") {
      property(keyword);
    } else {
      scan_.fail_at(keyword, "unknown PLY header keyword " + quote(keyword) +
                                 " (expected format, element, property, comment or end_header)");
    }
  }

  void format(std::string_view keyword) {
    if (header_.format) scan_.fail_at(keyword, "a second 'format' line");
    const std::string_view name = scan_.token("a format name");
    if (name == "ascii") {
      header_.format = PlyFormat::Ascii;
    } else if (name == "binary_little_endian") {
      header_.format = PlyFormat::BinaryLittle;
    } else if (name == "binary_big_endian") {
      header_.format = PlyFormat::BinaryBig;
    } else {
      scan_.fail_at(name, "unknown PLY format " + quote(name) + " (ascii, binary_little_endian or binary_big_endian)");
    }
    const std::string_view version = scan_.token("a format version");
    if (version != "1.0") scan_.fail_at(version, "unsupported PLY version " + quote(version) + " (1.0 is read)");
    scan_.expect_line_end("'format'");
  }

  void element() {
    PlyElement e;
    const std::string_view name = scan_.token("an element name");
    for (const PlyElement& other : header_.elements) {
      if (other.name == name) scan_.fail_at(name, "element " + quote(name) + " is declared twice");
    }
    e.name = name;
    e.count = scan_.integer(scan_.token("an element count"), 0, kMaxCount, "an element count");
    scan_.expect_line_end("'element'");
    header_.elements.push_back(std::move(e));
  }

  PlyType type(std::string_view name) const {
    for (const TypeInfo& t : kTypes) {
      if (name == t.name || name == t.alias) return t.type;
    }
    scan_.fail_at(name, "unknown PLY property type " + quote(name));
  }

  void property(std::string_view keyword) {
    if (header_.elements.empty()) scan_.fail_at(keyword, "a 'property' line before any 'element' line");
    PlyProperty p;
    const std::string_view first = scan_.token("a property type");
    if (first == "list") {
      p.is_list = true;
      const std::string_view count_type = scan_.token("a list length type");
      p.count_type = type(count_type);
      if (!is_integral(p.count_type)) scan_.fail_at(count_type, "a list length type must be an integer type");
      p.type = type(scan_.token("a list item type"));
    } else {
      p.type = type(first);
    }
    const std::string_view name = scan_.token("a property name");
    PlyElement& e = header_.elements.back();
    for (const PlyProperty& other : e.properties) {
      if (other.name == name)
        scan_.fail_at(name, "property " + quote(name) + " of element '" + e.name + "' is declared twice");
    }
    p.name = name;
    scan_.expect_line_end("'property'");
    e.properties.push_back(std::move(p));
  }

  TextScanner scan_;
  ReadContext& ctx_;
  PlyHeader header_;
};

// ---------------------------------------------------------------------------
// What the engine takes from the elements
// ---------------------------------------------------------------------------

constexpr int kNone = -1;

// Property slots of the vertex and face elements.
struct Layout {
  int vertex = kNone, face = kNone;  // element positions
  int xyz[3] = {kNone, kNone, kNone}, rgb[3] = {kNone, kNone, kNone};
  int corners = kNone;  // the face's index list
};

int find_property(const PlyElement& e, std::string_view name) {
  for (std::size_t i = 0; i < e.properties.size(); ++i) {
    if (e.properties[i].name == name) return static_cast<int>(i);
  }
  return kNone;
}

Layout layout_of(const PlyHeader& h, const ReadContext& ctx) {
  Layout l;
  for (std::size_t i = 0; i < h.elements.size(); ++i) {
    if (h.elements[i].name == "vertex") l.vertex = static_cast<int>(i);
    if (h.elements[i].name == "face") l.face = static_cast<int>(i);
  }
  if (l.vertex == kNone) ctx.fail(0, 0, "the PLY header declares no 'vertex' element");
  const PlyElement& v = h.elements[l.vertex];
  const char* axes[3] = {"x", "y", "z"};
  const char* channels[3] = {"red", "green", "blue"};
  for (int k = 0; k < 3; ++k) {
    l.xyz[k] = find_property(v, axes[k]);
    if (l.xyz[k] == kNone || v.properties[l.xyz[k]].is_list) {
      ctx.fail(0, 0, std::string("the PLY 'vertex' element has no scalar property '") + axes[k] + "'");
    }
    l.rgb[k] = find_property(v, channels[k]);
    if (l.rgb[k] != kNone && v.properties[l.rgb[k]].is_list) l.rgb[k] = kNone;
  }
  if (l.rgb[0] == kNone || l.rgb[1] == kNone || l.rgb[2] == kNone) l.rgb[0] = kNone;
  if (l.face != kNone) {
    const PlyElement& f = h.elements[l.face];
    l.corners = find_property(f, "vertex_indices");
    if (l.corners == kNone) l.corners = find_property(f, "vertex_index");
    if (l.corners == kNone || !f.properties[l.corners].is_list || !is_integral(f.properties[l.corners].type)) {
      ctx.fail(0, 0, "the PLY 'face' element has no integer list property 'vertex_indices'");
    }
  }
  return l;
}

// Refuses a body that cannot hold what the header declares, before any
// allocation: each value takes at least its size (binary) or 2 bytes (ascii).
void check_body_size(const PlyHeader& h, std::size_t body_bytes, const ReadContext& ctx) {
  std::uint64_t needed = 0;
  for (const PlyElement& e : h.elements) {
    if (e.properties.empty() && e.count > 0) {
      ctx.fail(0, 0,
               "the PLY element '" + e.name + "' declares " + std::to_string(e.count) + " items but no properties");
    }
    std::uint64_t per_element = 0;
    for (const PlyProperty& p : e.properties) {
      per_element += *h.format != PlyFormat::Ascii ? info(p.is_list ? p.count_type : p.type).size : 2;
    }
    std::uint64_t bytes = 0;
    if (__builtin_mul_overflow(per_element, static_cast<std::uint64_t>(e.count), &bytes) ||
        __builtin_add_overflow(needed, bytes, &needed)) {
      needed = std::numeric_limits<std::uint64_t>::max();
      break;
    }
  }
  if (needed > body_bytes) {
    ctx.fail(0, 0,
             "truncated or corrupt: the PLY header declares elements needing at least " + std::to_string(needed) +
                 " bytes, the body has " + std::to_string(body_bytes));
  }
}

// ---------------------------------------------------------------------------
// Body: one element reader over two value sources (ascii tokens, binary bytes)
// ---------------------------------------------------------------------------

class AsciiSource {
 public:
  AsciiSource(std::string_view body, std::size_t first_line, ReadContext& ctx)
      : scan_(body, ctx, '\0', first_line), ctx_(ctx) {}

  void begin(const PlyElement& e, std::int64_t i) {
    if (!scan_.next_line()) {
      ctx_.fail(0, 0,
                "truncated: the file ends after " + std::to_string(i) + " of " + std::to_string(e.count) + " '" +
                    e.name + "' elements");
    }
  }
  void end(const PlyElement& e) { scan_.expect_line_end(("a '" + e.name + "' element").c_str()); }
  double real(PlyType t, const char* what) {
    const std::string_view tok = scan_.token(what);
    if (is_integral(t)) return static_cast<double>(scan_.integer(tok, info(t).lo, info(t).hi, what));
    return t == PlyType::Float32 ? scan_.coordinate(tok, what) : scan_.real(tok, what);
  }
  std::int64_t integer(PlyType t, const char* what) {
    return scan_.integer(scan_.token(what), info(t).lo, info(t).hi, what);
  }
  template <typename E>
  [[noreturn]] void fail(const std::string& what) const {
    ctx_.fail<E>(scan_.line(), 0, what);
  }
  void finish() {
    if (scan_.next_line()) ctx_.defect(scan_.line(), "data after the last PLY element", "", "ignored");
  }

 private:
  TextScanner scan_;
  ReadContext& ctx_;
};

bool host_is_big_endian() {
  const std::uint16_t probe = 1;
  unsigned char first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

class BinarySource {
 public:
  BinarySource(std::string_view body, bool big_endian, ReadContext& ctx)
      : p_(body.data()), end_(body.data() + body.size()), swap_(big_endian != host_is_big_endian()), ctx_(ctx) {}

  void begin(const PlyElement& e, std::int64_t i) {
    element_ = &e;
    index_ = i;
  }
  void end(const PlyElement&) {}
  double real(PlyType t, const char*) {
    switch (t) {
      case PlyType::Int8:
        return take<std::int8_t>();
      case PlyType::UInt8:
        return take<std::uint8_t>();
      case PlyType::Int16:
        return take<std::int16_t>();
      case PlyType::UInt16:
        return take<std::uint16_t>();
      case PlyType::Int32:
        return take<std::int32_t>();
      case PlyType::UInt32:
        return take<std::uint32_t>();
      case PlyType::Float32:
        return take<float>();
      case PlyType::Float64:
        return take<double>();
    }
    return 0;
  }
  std::int64_t integer(PlyType t, const char* what) { return static_cast<std::int64_t>(real(t, what)); }
  template <typename E>
  [[noreturn]] void fail(const std::string& what) const {
    ctx_.fail<E>(0, 0, "'" + element_->name + "' element " + std::to_string(index_) + ": " + what);
  }
  void finish() {
    if (p_ != end_)
      ctx_.defect(0, "bytes after the last PLY element", " (" + std::to_string(end_ - p_) + " bytes)", "ignored");
  }

 private:
  template <typename T>
  T take() {
    if (static_cast<std::size_t>(end_ - p_) < sizeof(T))
      fail<ParseError>("truncated: the file ends inside this element");
    unsigned char raw[sizeof(T)];
    std::memcpy(raw, p_, sizeof(T));
    p_ += sizeof(T);
    if (swap_) {
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(raw[k], raw[sizeof(T) - 1 - k]);
    }
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }

  const char* p_;
  const char* end_;
  bool swap_;
  ReadContext& ctx_;
  const PlyElement* element_ = nullptr;
  std::int64_t index_ = 0;
};

template <typename Source>
class BodyReader {
 public:
  BodyReader(const PlyHeader& h, const Layout& l, Source& src, ReadContext& ctx) : h_(h), l_(l), src_(src), ctx_(ctx) {}

  MeshSoup read() {
    const PlyElement& v = h_.elements[l_.vertex];
    soup_.positions.reserve(static_cast<std::size_t>(v.count));
    if (l_.rgb[0] != kNone) soup_.colors.reserve(static_cast<std::size_t>(v.count));
    if (l_.face != kNone) {
      const auto faces = static_cast<std::size_t>(h_.elements[l_.face].count);
      soup_.polygon_sizes.reserve(faces);
      soup_.indices.reserve(3 * faces);  // triangles are the common case; polygons grow it
    }
    for (std::size_t e = 0; e < h_.elements.size(); ++e) {
      const PlyElement& el = h_.elements[e];
      for (std::int64_t i = 0; i < el.count; ++i) {
        src_.begin(el, i);
        if (static_cast<int>(e) == l_.vertex) {
          vertex(el, i);
        } else if (static_cast<int>(e) == l_.face) {
          face(el);
        } else {
          skip(el);
        }
        src_.end(el);
      }
    }
    src_.finish();
    return std::move(soup_);
  }

 private:
  void vertex(const PlyElement& el, std::int64_t i) {
    Vec3 p, c;
    for (std::size_t k = 0; k < el.properties.size(); ++k) {
      const PlyProperty& prop = el.properties[k];
      if (prop.is_list) {
        skip_list(prop);
        continue;
      }
      const double value = src_.real(prop.type, "a vertex value");
      const int slot = static_cast<int>(k);
      for (int a = 0; a < 3; ++a) {
        if (slot == l_.xyz[a]) p[a] = coordinate(value, i);
        if (l_.rgb[0] != kNone && slot == l_.rgb[a])
          c[a] = static_cast<float>(is_integral(prop.type) ? value / 255.0 : value);
      }
    }
    soup_.positions.push_back(p);
    if (l_.rgb[0] != kNone) soup_.colors.push_back(c);
  }

  float coordinate(double value, std::int64_t i) const {
    if (!std::isfinite(value) || std::fabs(value) > std::numeric_limits<float>::max()) {
      src_.template fail<NonFiniteError>("vertex " + std::to_string(i) +
                                         " has a non-finite (or beyond float range) coordinate; fix or remove it");
    }
    return static_cast<float>(value);
  }

  void face(const PlyElement& el) {
    const std::int64_t n_vertices = h_.elements[l_.vertex].count;
    for (std::size_t k = 0; k < el.properties.size(); ++k) {
      const PlyProperty& prop = el.properties[k];
      if (static_cast<int>(k) != l_.corners) {
        prop.is_list ? skip_list(prop) : static_cast<void>(src_.real(prop.type, "a face value"));
        continue;
      }
      const std::int64_t n = list_length(prop);
      for (std::int64_t c = 0; c < n; ++c) {
        const std::int64_t index = src_.integer(prop.type, "a vertex index");
        if (index < 0 || index >= n_vertices) {
          src_.template fail<IndexRangeError>("face references vertex " + std::to_string(index) +
                                              " but the header declares " + std::to_string(n_vertices) + " vertices");
        }
        soup_.indices.push_back(index);
      }
      if (n < 3) {
        ctx_.defect(0, "face with fewer than 3 corners", "", "dropped");
        soup_.indices.resize(soup_.indices.size() - static_cast<std::size_t>(n));
      } else {
        soup_.polygon_sizes.push_back(static_cast<std::uint32_t>(n));
      }
    }
  }

  std::int64_t list_length(const PlyProperty& prop) {
    const std::int64_t n = src_.integer(prop.count_type, "a list length");
    if (n < 0) src_.template fail<ParseError>("negative list length " + std::to_string(n));
    return n;
  }

  void skip_list(const PlyProperty& prop) {
    const std::int64_t n = list_length(prop);
    for (std::int64_t c = 0; c < n; ++c) src_.real(prop.type, "a list item");
  }

  void skip(const PlyElement& el) {
    for (const PlyProperty& prop : el.properties)
      prop.is_list ? skip_list(prop) : static_cast<void>(src_.real(prop.type, "a value"));
  }

  const PlyHeader& h_;
  const Layout& l_;
  Source& src_;
  ReadContext& ctx_;
  MeshSoup soup_;
};

}  // namespace

MeshSoup read_ply(std::string_view bytes, ReadContext& ctx) {
  const PlyHeader header = HeaderParser(bytes, ctx).parse();
  const Layout layout = layout_of(header, ctx);
  const std::string_view body = bytes.substr(header.body_offset);
  check_body_size(header, body.size(), ctx);
  if (*header.format == PlyFormat::Ascii) {
    check_no_binary(body, ctx, "ascii PLY", header.body_first_line);
    AsciiSource src(body, header.body_first_line, ctx);
    return BodyReader<AsciiSource>(header, layout, src, ctx).read();
  }
  BinarySource src(body, *header.format == PlyFormat::BinaryBig, ctx);
  return BodyReader<BinarySource>(header, layout, src, ctx).read();
}

}  // namespace r3m::mesh_io
