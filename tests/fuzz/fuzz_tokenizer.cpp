// libFuzzer harness for CLIP's BPE tokenizer with the real vocabulary
// (tests/data/shared/clip/bpe_simple_vocab_16e6.txt.gz, or $R3M_FUZZ_VOCAB),
// on arbitrary bytes: valid and invalid UTF-8, HTML references, any
// whitespace. Contract: tokenize() never throws for a context length >= 2
// (ConfigError with one line below 2); its ids start with <|startoftext|>,
// end with <|endoftext|>, lie in [0, vocab_size) and number at most the
// context length, truncated exactly when the text needs more; encode() is
// deterministic (a cached word gives what BPE gave); clean_text() returns
// valid UTF-8 (PCRE2 matches it unchecked). Seeds: tests/data/fuzz_seeds/tokenizer.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "r3m/clip/tokenizer.h"
#include "r3m/core/errors.h"

namespace {

const r3m::clip::Tokenizer& tokenizer() {
  static const r3m::clip::Tokenizer t = [] {
    const char* path = std::getenv("R3M_FUZZ_VOCAB");
    return r3m::clip::Tokenizer::load(path ? path : R3M_SHARED_DATA "/clip/bpe_simple_vocab_16e6.txt.gz");
  }();
  return t;
}

// Strict UTF-8: no overlongs, surrogates or code points past U+10FFFF.
bool valid_utf8(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return false;
    char32_t cp = n == 1 ? c : c & (0x7F >> n);
    for (int k = 1; k < n; ++k) {
      const auto t = static_cast<unsigned char>(s[i + k]);
      if ((t >> 6) != 0x2) return false;
      cp = (cp << 6) | (t & 0x3F);
    }
    static constexpr char32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF) return false;
    i += n;
  }
  return true;
}

void check_tokens(const r3m::clip::TokenizedText& t, int64_t context, size_t body) {
  using r3m::clip::Tokenizer;
  const int64_t vocab = tokenizer().vocab_size();
  if (t.ids.size() < 2 || static_cast<int64_t>(t.ids.size()) > context) r3m::fuzz::bug("token count out of range");
  if (t.ids.front() != Tokenizer::kStartToken || t.ids.back() != Tokenizer::kEndToken)
    r3m::fuzz::bug("missing start or end token");
  for (int64_t id : t.ids)
    if (id < 0 || id >= vocab) r3m::fuzz::bug("token id outside the vocabulary", std::to_string(id));
  if (t.truncated != (static_cast<int64_t>(body) + 2 > context)) r3m::fuzz::bug("truncated flag is wrong");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  r3m::fuzz::succeeds_or_refuses<r3m::fuzz::Never>([&] {
    const std::string clean = r3m::clip::clean_text(text);
    if (!valid_utf8(clean)) r3m::fuzz::bug("clean_text returned invalid UTF-8");
    const std::vector<int64_t> body = tokenizer().encode(text);
    if (tokenizer().encode(text) != body) r3m::fuzz::bug("encode is not deterministic");
    check_tokens(tokenizer().tokenize(text), r3m::clip::Tokenizer::kDefaultContext, body.size());
    const int64_t context = size > 0 ? 2 + data[0] % 100 : 2;
    check_tokens(tokenizer().tokenize(text, context), context, body.size());
  });
  r3m::fuzz::succeeds_or_refuses<r3m::ConfigError>([&] {
    tokenizer().tokenize(text, size > 0 ? -static_cast<int64_t>(data[0] % 3) + 1 : 1);
    r3m::fuzz::bug("a context length below 2 was accepted");
  });
  return 0;
}
