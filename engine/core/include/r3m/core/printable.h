#pragma once
/// Text read from a file (a record name, a token, a JSON key) made fit for
/// the one-line messages of r3m::Error: a newline or a control byte inside a
/// hostile name must not split or garble the line the user sees.
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace r3m {

/// `text` with printable ASCII kept and every other byte as \xNN, cut after
/// `max_shown` bytes ("..." marks the cut).
inline std::string printable(std::string_view text, std::size_t max_shown = std::string_view::npos) {
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max_shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (text.size() > max_shown) out += "...";
  return out;
}

/// The first line of a library's message (libtorch's jit errors run to
/// several, with a source excerpt), printable, at most `max_shown` bytes.
inline std::string first_line(std::string_view message, std::size_t max_shown = 200) {
  return printable(message.substr(0, message.find_first_of("\r\n")), max_shown);
}

}  // namespace r3m
