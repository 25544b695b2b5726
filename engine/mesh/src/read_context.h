#pragma once
// What every strict mesh reader shares: where errors point (file, line,
// column, token), and the policy for recoverable defects (refuse, or accept
// with one aggregated warning per kind under LoadOptions::lenient).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "r3m/core/errors.h"
#include "r3m/core/printable.h"

namespace r3m::mesh_io {

/// `text` for a one-line message: printable ASCII kept, other bytes as \xNN,
/// cut after `max_shown` characters ("..." marks the cut).
using r3m::printable;

/// A token quoted for a message: printable, at most 40 characters.
inline std::string quote(std::string_view token) { return "'" + printable(token, 40) + "'"; }

class ReadContext {
 public:
  ReadContext(std::string_view source, bool lenient) : source_("'" + printable(source) + "'"), lenient_(lenient) {}

  /// "'path' line 3, column 7: " (column 0 leaves the column out, line 0 both).
  std::string where(std::size_t line, std::size_t column = 0) const;
  /// "'path': " for messages with no line (binary formats).
  std::string file() const { return source_ + ": "; }

  template <typename E = ParseError>
  [[noreturn]] void fail(std::size_t line, std::size_t column, const std::string& what) const {
    throw E(where(line, column) + what);
  }

  /// A recoverable defect of kind `what` (a fixed phrase, so repeats
  /// aggregate). Strict mode throws ParseError with `what`, `detail` (this
  /// occurrence, e.g. the token) and a hint at --lenient; lenient mode counts
  /// it for one warning saying `what` and the `action` taken ("skipped").
  void defect(std::size_t line, const std::string& what, const std::string& detail, const char* action);

  bool lenient() const { return lenient_; }

  /// One warning per defect kind, in order of first appearance.
  std::vector<std::string> warnings() const;

 private:
  struct Defect {
    std::string what, action;
    std::size_t first_line = 0, count = 0;
  };
  std::string source_;
  bool lenient_;
  std::vector<Defect> defects_;
};

}  // namespace r3m::mesh_io
