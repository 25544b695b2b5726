#pragma once
// Line and token scanning for the text mesh formats, with one strict number
// parser (std::from_chars): a token is a whole number of the expected type,
// in range, or the file is refused with its line, column and the token.
#include <cstdint>
#include <string_view>

#include "read_context.h"

namespace r3m::mesh_io {

/// Throws ParseError when `text` holds a NUL byte (binary data in a text
/// format), naming the line (`text` starts at `first_line`). `format` names
/// the format in the message.
void check_no_binary(std::string_view text, const ReadContext& ctx, const char* format, std::size_t first_line = 1);

class TextScanner {
 public:
  /// Lines end in LF or CRLF; a lone CR is a defect (ctx decides). Tokens are
  /// separated by spaces and tabs; `comment` (when not '\0') at the start of
  /// a token comments out the rest of the line.
  TextScanner(std::string_view text, ReadContext& ctx, char comment = '\0', std::size_t first_line = 1);

  /// Moves to the next line that holds a token; false at the end of the text.
  bool next_line();
  /// True when the current line has another token.
  bool has_token();
  /// The next token of the current line; fails with "expected `what`" at the line's end.
  std::string_view token(const char* what);
  /// The rest of the current line, trimmed (names, comments); consumes it.
  std::string_view rest();
  /// Fails when the current line has tokens left; `what` names the line's record.
  void expect_line_end(const char* what);

  std::size_t line() const { return line_; }
  std::size_t column(std::string_view token) const { return static_cast<std::size_t>(token.data() - line_start_) + 1; }
  /// Byte offset, in the scanned text, of the line after the current one.
  std::size_t next_line_offset() const { return static_cast<std::size_t>(next_ - begin_); }

  /// A whole decimal integer in [lo, hi].
  std::int64_t integer(std::string_view token, std::int64_t lo, std::int64_t hi, const char* what) const;
  /// A whole finite decimal number (NonFiniteError for nan/inf).
  double real(std::string_view token, const char* what) const;
  /// A real that also fits a 32-bit float (vertex coordinates).
  float coordinate(std::string_view token, const char* what) const;

  template <typename E = ParseError>
  [[noreturn]] void fail_at(std::string_view token, const std::string& what) const {
    ctx_.fail<E>(line_, column(token), what);
  }

 private:
  const char* begin_;
  const char* end_;
  const char* next_;        // start of the line after the current one
  const char* line_start_;  // current line
  const char* line_end_;    // current line, before its LF / CRLF / CR
  const char* pos_;         // scan position within the current line
  std::size_t line_;
  char comment_;
  ReadContext& ctx_;
};

}  // namespace r3m::mesh_io
