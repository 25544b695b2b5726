// Text normalization for the tokenizer. Unicode classes come from PCRE2 (UCP)
// and lower-casing from glibc's C.UTF-8 tables, so no global locale is set.
#define PCRE2_CODE_UNIT_WIDTH 8
#include "unicode_text.h"

#include <pcre2.h>

#include <cctype>
#include <locale>
#include <map>
#include <memory>
#include <stdexcept>

namespace r3m::clip::detail {

namespace {

// Length of a UTF-8 sequence from its lead byte; 0 for an invalid lead.
int sequence_length(unsigned char lead) {
  if (lead < 0x80) return 1;
  if ((lead >> 5) == 0x6) return 2;
  if ((lead >> 4) == 0xE) return 3;
  if ((lead >> 3) == 0x1E) return 4;
  return 0;
}

// Decodes one sequence at text[i], advancing i; U+FFFD on malformed input.
char32_t decode_one(const std::string& text, size_t& i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  const int len = sequence_length(lead);
  if (len == 0 || i + len > text.size()) {
    ++i;
    return 0xFFFD;
  }
  if (len == 1) return static_cast<char32_t>(text[i++]);
  char32_t cp = lead & (0x7F >> len);
  for (int k = 1; k < len; ++k) {
    const auto c = static_cast<unsigned char>(text[i + k]);
    if ((c >> 6) != 0x2) {
      ++i;
      return 0xFFFD;
    }
    cp = (cp << 6) | (c & 0x3F);
  }
  i += len;
  // Overlong forms, surrogates and values past U+10FFFF are not UTF-8 (and
  // would make PCRE2, which is told the text is valid, misbehave).
  static constexpr char32_t kMinForLength[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinForLength[len] || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF) return 0xFFFD;
  return cp;
}

const std::ctype<wchar_t>* utf8_ctype(const std::locale& loc) {
  return std::has_facet<std::ctype<wchar_t>>(loc) ? &std::use_facet<std::ctype<wchar_t>>(loc) : nullptr;
}

std::locale make_utf8_locale() {
  try {
    return std::locale("C.UTF-8");
  } catch (const std::runtime_error&) {
    return std::locale::classic();  // ASCII lower-casing only
  }
}

// The entities prompts realistically contain; the full HTML5 table (2231
// names) is not reproduced.
const std::map<std::string, char32_t>& named_entities() {
  static const std::map<std::string, char32_t> table = {
      {"amp", '&'},     {"lt", '<'},       {"gt", '>'},       {"quot", '"'},     {"apos", '\''},
      {"nbsp", 0xA0},   {"copy", 0xA9},    {"reg", 0xAE},     {"deg", 0xB0},     {"times", 0xD7},
      {"divide", 0xF7}, {"ndash", 0x2013}, {"mdash", 0x2014}, {"lsquo", 0x2018}, {"rsquo", 0x2019},
      {"ldquo", 0x201C}, {"rdquo", 0x201D}, {"hellip", 0x2026}, {"euro", 0x20AC}, {"trade", 0x2122},
      {"eacute", 0xE9}, {"egrave", 0xE8}, {"agrave", 0xE0}, {"uuml", 0xFC},    {"ouml", 0xF6},
      {"auml", 0xE4},   {"szlig", 0xDF},   {"ccedil", 0xE7},  {"ntilde", 0xF1},  {"middot", 0xB7}};
  return table;
}

// Parses "&#123;" / "&#x1F;" / "&name;" at text[i]; returns the code point
// and the consumed length, or 0 length when it is not a reference.
std::pair<char32_t, size_t> parse_reference(const std::string& text, size_t i) {
  const size_t semi = text.find(';', i);
  if (semi == std::string::npos || semi - i > 32) return {0, 0};
  const std::string body = text.substr(i + 1, semi - i - 1);
  if (body.size() >= 2 && body[0] == '#') {
    const bool hex = body[1] == 'x' || body[1] == 'X';
    const std::string digits = body.substr(hex ? 2 : 1);
    if (digits.empty() || digits.find_first_not_of(hex ? "0123456789abcdefABCDEF" : "0123456789") != std::string::npos)
      return {0, 0};
    // Saturating: "&#99999999999999999999;" is U+FFFD, as in Python, not an
    // exception (std::stoul threw std::out_of_range on it).
    unsigned long cp = 0;
    for (char d : digits) {
      cp = cp * (hex ? 16 : 10) + static_cast<unsigned long>(std::isdigit(static_cast<unsigned char>(d))
                                                                 ? d - '0'
                                                                 : std::tolower(static_cast<unsigned char>(d)) - 'a' + 10);
      if (cp > 0x10FFFF) break;
    }
    const bool valid = cp != 0 && cp <= 0x10FFFF && (cp < 0xD800 || cp > 0xDFFF);
    return {valid ? static_cast<char32_t>(cp) : 0xFFFD, semi - i + 1};
  }
  const auto it = named_entities().find(body);
  if (it == named_entities().end()) return {0, 0};
  return {it->second, semi - i + 1};
}

}  // namespace

std::u32string utf8_decode(const std::string& text) {
  std::u32string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) out.push_back(decode_one(text, i));
  return out;
}

void utf8_append(std::string& out, char32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xC0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xE0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  } else {
    out.push_back(static_cast<char>(0xF0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3F)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3F)));
  }
}

std::string utf8_encode(const std::u32string& text) {
  std::string out;
  out.reserve(text.size());
  for (char32_t cp : text) utf8_append(out, cp);
  return out;
}

std::string to_lower(const std::string& text) {
  const std::locale loc = make_utf8_locale();
  const std::ctype<wchar_t>* ctype = utf8_ctype(loc);
  std::u32string cps = utf8_decode(text);
  for (char32_t& cp : cps) {
    if (ctype) {
      cp = static_cast<char32_t>(ctype->tolower(static_cast<wchar_t>(cp)));
    } else if (cp >= 'A' && cp <= 'Z') {
      cp += 'a' - 'A';
    }
  }
  return utf8_encode(cps);
}

std::string html_unescape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    if (text[i] == '&') {
      const auto [cp, length] = parse_reference(text, i);
      if (length > 0) {
        utf8_append(out, cp);
        i += length;
        continue;
      }
    }
    out.push_back(text[i++]);
  }
  return out;
}

std::string collapse_whitespace(const std::string& text) {
  int error = 0;
  PCRE2_SIZE offset = 0;
  std::unique_ptr<pcre2_code, decltype(&pcre2_code_free)> re(
      pcre2_compile(reinterpret_cast<PCRE2_SPTR>("\\s+"), PCRE2_ZERO_TERMINATED, PCRE2_UTF | PCRE2_UCP, &error,
                    &offset, nullptr),
      &pcre2_code_free);
  if (!re) throw std::logic_error("collapse_whitespace: pattern does not compile");
  std::string out(text.size() + 1, '\0');
  PCRE2_SIZE out_len = out.size();
  const int rc = pcre2_substitute(re.get(), reinterpret_cast<PCRE2_SPTR>(text.data()), text.size(), 0,
                                  PCRE2_SUBSTITUTE_GLOBAL | PCRE2_NO_UTF_CHECK, nullptr, nullptr,
                                  reinterpret_cast<PCRE2_SPTR>(" "), 1,
                                  reinterpret_cast<PCRE2_UCHAR*>(out.data()), &out_len);
  // Replacing runs by one space never grows the text; invalid UTF-8 was
  // already replaced by the caller's decode/encode round trip.
  if (rc < 0) throw std::logic_error("collapse_whitespace: substitution failed");
  out.resize(out_len);
  const size_t first = out.find_first_not_of(' ');
  if (first == std::string::npos) return {};
  return out.substr(first, out.find_last_not_of(' ') - first + 1);
}

}  // namespace r3m::clip::detail
