#pragma once
// Internal: UTF-8 and text-cleaning helpers shared by the tokenizer.
#include <string>
#include <vector>

namespace r3m::clip::detail {

/// Decodes UTF-8; invalid bytes become U+FFFD (as Python's errors="replace").
std::u32string utf8_decode(const std::string& text);
/// Encodes code points as UTF-8.
std::string utf8_encode(const std::u32string& text);
/// Appends one code point as UTF-8.
void utf8_append(std::string& out, char32_t cp);
/// Unicode simple lower-casing (via the C.UTF-8 locale's tables; ASCII if absent).
std::string to_lower(const std::string& text);
/// Python html.unescape for numeric references and the common named entities.
std::string html_unescape(const std::string& text);
/// Replaces every run of Unicode whitespace by one space and trims both ends.
std::string collapse_whitespace(const std::string& text);

}  // namespace r3m::clip::detail
