#include "text_scan.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace r3m::mesh_io {

void check_no_binary(std::string_view text, const ReadContext& ctx, const char* format, std::size_t first_line) {
  const auto nul = text.find('\0');
  if (nul == std::string_view::npos) return;
  const auto line = first_line + static_cast<std::size_t>(std::count(text.begin(), text.begin() + nul, '\n'));
  ctx.fail(line, 0, std::string("holds binary data (a NUL byte): not a text ") + format + " file");
}

TextScanner::TextScanner(std::string_view text, ReadContext& ctx, char comment, std::size_t first_line)
    : begin_(text.data()),
      end_(text.data() + text.size()),
      next_(begin_),
      line_start_(begin_),
      line_end_(begin_),
      pos_(begin_),
      line_(first_line - 1),
      comment_(comment),
      ctx_(ctx) {}

bool TextScanner::next_line() {
  while (next_ < end_) {
    ++line_;
    line_start_ = pos_ = next_;
    const auto* lf = static_cast<const char*>(std::memchr(next_, '\n', static_cast<std::size_t>(end_ - next_)));
    const char* stop = lf ? lf : end_;
    const auto* cr = static_cast<const char*>(std::memchr(next_, '\r', static_cast<std::size_t>(stop - next_)));
    if (cr && cr + 1 != lf) {  // a CR not followed by LF ends a line of its own
      ctx_.defect(line_, "lone CR line ending", " (lines end in LF or CRLF)", "read as a line break");
      line_end_ = cr;
      next_ = cr + 1;
    } else {
      line_end_ = cr ? cr : stop;
      next_ = lf ? lf + 1 : end_;
    }
    if (has_token()) return true;
  }
  return false;
}

bool TextScanner::has_token() {
  while (pos_ < line_end_ && (*pos_ == ' ' || *pos_ == '\t')) ++pos_;
  if (pos_ < line_end_ && comment_ != '\0' && *pos_ == comment_) pos_ = line_end_;
  return pos_ < line_end_;
}

std::string_view TextScanner::token(const char* what) {
  if (!has_token())
    ctx_.fail(line_, static_cast<std::size_t>(pos_ - line_start_) + 1,
              std::string("expected ") + what + " before the end of the line");
  const char* start = pos_;
  while (pos_ < line_end_ && *pos_ != ' ' && *pos_ != '\t') ++pos_;
  return {start, static_cast<std::size_t>(pos_ - start)};
}

std::string_view TextScanner::rest() {
  has_token();
  const char* end = line_end_;
  while (end > pos_ && (end[-1] == ' ' || end[-1] == '\t')) --end;
  std::string_view out(pos_, static_cast<std::size_t>(end - pos_));
  pos_ = line_end_;
  return out;
}

void TextScanner::expect_line_end(const char* what) {
  if (!has_token()) return;
  const std::string_view extra = token("a token");
  fail_at(extra, std::string("unexpected ") + quote(extra) + " after the values of " + what);
}

namespace {

// from_chars takes no '+'; strtod-style files sometimes write one.
std::string_view without_plus(std::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
  return token;
}

}  // namespace

std::int64_t TextScanner::integer(std::string_view token, std::int64_t lo, std::int64_t hi, const char* what) const {
  const std::string_view digits = without_plus(token);
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (ec == std::errc::result_out_of_range && end == digits.data() + digits.size()) {
    fail_at(token, std::string(what) + " " + quote(token) + " does not fit in a 64-bit integer");
  }
  if (ec != std::errc() || end != digits.data() + digits.size()) {
    fail_at(token, std::string(what) + " must be an integer, got " + quote(token));
  }
  if (value < lo || value > hi) {
    fail_at(token, std::string(what) + " " + quote(token) + " is out of range [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
  }
  return value;
}

double TextScanner::real(std::string_view token, const char* what) const {
  const std::string_view digits = without_plus(token);
  double value = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if ((ec != std::errc() && ec != std::errc::result_out_of_range) || end != digits.data() + digits.size()) {
    fail_at(token, std::string(what) + " must be a number, got " + quote(token));
  }
  if (ec == std::errc::result_out_of_range) {
    // Underflow rounds to (almost) zero like any float conversion; overflow is refused.
    value = std::strtod(std::string(digits).c_str(), nullptr);
    if (std::isinf(value)) fail_at(token, std::string(what) + " " + quote(token) + " overflows a double");
  }
  if (!std::isfinite(value)) {
    fail_at<NonFiniteError>(token, std::string(what) + " is not finite (" + quote(token) + "); fix or remove it");
  }
  return value;
}

float TextScanner::coordinate(std::string_view token, const char* what) const {
  const double value = real(token, what);
  if (std::fabs(value) > std::numeric_limits<float>::max()) {
    fail_at(token, std::string(what) + " " + quote(token) + " is out of range for a 32-bit float");
  }
  return static_cast<float>(value);
}

}  // namespace r3m::mesh_io
