#pragma once
/// CLIP's byte-level BPE tokenizer (the reference SimpleTokenizer): text is
/// HTML-unescaped, whitespace-collapsed and lower-cased, split by CLIP's
/// pre-tokenizer pattern (Unicode categories through PCRE2), each piece mapped
/// through the byte-to-unicode table and merged with the 48894 BPE merges.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace r3m::clip {

/// Token ids of one prompt, with start and end tokens, not padded.
struct TokenizedText {
  std::vector<int64_t> ids;  ///< start token, BPE ids, end token (at most the context length)
  bool truncated = false;    ///< true when the prompt was cut to fit the context (the end token is kept)
};

/// An immutable tokenizer; copies share the vocabulary and are thread-safe.
class Tokenizer {
 public:
  static constexpr int64_t kStartToken = 49406;       ///< <|startoftext|>
  static constexpr int64_t kEndToken = 49407;         ///< <|endoftext|>
  static constexpr int64_t kDefaultContext = 77;      ///< CLIP's context length

  /// Reads bpe_simple_vocab_16e6.txt.gz (gzip). Throws FileNotFoundError,
  /// ParseError (not gzip, too few merges).
  static Tokenizer load(const std::filesystem::path& vocab_gz);

  /// BPE ids of the cleaned text, without start/end tokens.
  std::vector<int64_t> encode(const std::string& text) const;

  /// Start + encode(text) + end; longer than `context_length` is truncated to
  /// `context_length` tokens whose last is the end token (and flagged).
  TokenizedText tokenize(const std::string& text, int64_t context_length = kDefaultContext) const;

  /// Number of tokens in the vocabulary (49408 for CLIP's file).
  int64_t vocab_size() const;

 private:
  struct Impl;
  explicit Tokenizer(std::shared_ptr<const Impl> impl);
  std::shared_ptr<const Impl> impl_;
};

/// Text normalization of the reference tokenizer (exposed for tests): HTML
/// unescape (twice, as the reference does), whitespace runs to one space,
/// trimmed, lower-cased. ftfy's mojibake repair is not reproduced.
std::string clean_text(const std::string& text);

}  // namespace r3m::clip
