// CLIP's SimpleTokenizer: vocabulary layout, pre-tokenizer and BPE merge loop
// follow the reference so that ids match token for token.
#define PCRE2_CODE_UNIT_WIDTH 8
#include "r3m/clip/tokenizer.h"

#include <pcre2.h>
#include <zlib.h>

#include <array>
#include <climits>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "r3m/core/errors.h"
#include "unicode_text.h"

namespace r3m::clip {

namespace {

// The reference keeps merges lines 1 .. 49152 - 256 - 2 (line 0 is a header).
constexpr size_t kMergeCount = 49152 - 256 - 2;

// The pre-tokenizer of the reference (regex module, IGNORECASE).
constexpr const char* kPattern =
    "<\\|startoftext\\|>|<\\|endoftext\\|>|'s|'t|'re|'ve|'m|'ll|'d|[\\p{L}]+|[\\p{N}]|[^\\s\\p{L}\\p{N}]+";

// GPT-2's byte-to-unicode table: printable bytes map to themselves, the rest
// to code points from 256 up, in the order the reference builds them.
std::vector<std::pair<unsigned, char32_t>> byte_unicode_pairs() {
  std::vector<std::pair<unsigned, char32_t>> pairs;
  std::array<bool, 256> printable{};
  auto keep = [&](unsigned lo, unsigned hi) {
    for (unsigned b = lo; b <= hi; ++b) {
      printable[b] = true;
      pairs.emplace_back(b, static_cast<char32_t>(b));
    }
  };
  keep('!', '~');
  keep(0xA1, 0xAC);
  keep(0xAE, 0xFF);
  char32_t next = 256;
  for (unsigned b = 0; b < 256; ++b)
    if (!printable[b]) pairs.emplace_back(b, next++);
  return pairs;
}

std::string read_gzip(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw FileNotFoundError("vocabulary file " + path.string() +
                            " does not exist; pass --vocab or run `textr3mesh-cli fetch-model ViT-B/32`");
  if (!std::filesystem::is_regular_file(path, ec)) throw NotAFileError(path.string() + " is not a regular file");
  gzFile file = gzopen(path.c_str(), "rb");
  if (!file) throw FileAccessError("cannot open vocabulary file " + path.string());
  std::string data;
  std::array<char, 1 << 16> buffer{};
  int n = 0;
  while ((n = gzread(file, buffer.data(), buffer.size())) > 0) data.append(buffer.data(), n);
  int err = Z_OK;
  const char* message = gzerror(file, &err);
  const std::string reason = message ? message : "";
  gzclose(file);
  if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
    throw ParseError("vocabulary file " + path.string() + " is not a valid gzip stream (" + reason + ")");
  return data;
}

struct Pcre2Code {
  pcre2_code* code = nullptr;
  Pcre2Code() = default;
  Pcre2Code(const Pcre2Code&) = delete;
  Pcre2Code& operator=(const Pcre2Code&) = delete;
  ~Pcre2Code() { pcre2_code_free(code); }
};

}  // namespace

struct Tokenizer::Impl {
  std::array<std::string, 256> byte_encoder;              // byte -> UTF-8 of its unicode stand-in
  std::unordered_map<std::string, int64_t> encoder;       // BPE symbol -> id
  std::unordered_map<std::string, int64_t> merge_ranks;   // "first second" -> rank
  Pcre2Code pattern;
  mutable std::mutex cache_mutex;
  mutable std::unordered_map<std::string, std::vector<int64_t>> cache;  // word -> ids (words repeat a lot)

  void build_vocab(const std::vector<std::pair<std::string, std::string>>& merges);
  void compile_pattern();
  std::vector<std::string> pieces(const std::string& text) const;
  std::vector<int64_t> bpe(const std::string& piece) const;
  std::vector<std::string> merge(std::vector<std::string> word) const;
};

void Tokenizer::Impl::build_vocab(const std::vector<std::pair<std::string, std::string>>& merges) {
  std::vector<std::string> vocab;
  for (const auto& [byte, cp] : byte_unicode_pairs()) {
    std::string s;
    detail::utf8_append(s, cp);
    byte_encoder[byte] = s;
    vocab.push_back(s);
  }
  for (size_t i = 0; i < 256; ++i) vocab.push_back(vocab[i] + "</w>");
  for (size_t i = 0; i < merges.size(); ++i) {
    vocab.push_back(merges[i].first + merges[i].second);
    merge_ranks.emplace(merges[i].first + " " + merges[i].second, static_cast<int64_t>(i));
  }
  vocab.push_back("<|startoftext|>");
  vocab.push_back("<|endoftext|>");
  for (size_t i = 0; i < vocab.size(); ++i) encoder[vocab[i]] = static_cast<int64_t>(i);
}

void Tokenizer::Impl::compile_pattern() {
  int error = 0;
  PCRE2_SIZE offset = 0;
  pattern.code = pcre2_compile(reinterpret_cast<PCRE2_SPTR>(kPattern), PCRE2_ZERO_TERMINATED,
                               PCRE2_UTF | PCRE2_UCP | PCRE2_CASELESS, &error, &offset, nullptr);
  if (!pattern.code) throw std::logic_error("CLIP pre-tokenizer pattern does not compile");
}

// All matches of the pattern, left to right (Python's re.findall).
std::vector<std::string> Tokenizer::Impl::pieces(const std::string& text) const {
  std::vector<std::string> out;
  std::unique_ptr<pcre2_match_data, decltype(&pcre2_match_data_free)> match(
      pcre2_match_data_create_from_pattern(pattern.code, nullptr), &pcre2_match_data_free);
  PCRE2_SIZE start = 0;
  const auto* subject = reinterpret_cast<PCRE2_SPTR>(text.data());
  while (start < text.size()) {
    const int rc = pcre2_match(pattern.code, subject, text.size(), start, PCRE2_NO_UTF_CHECK, match.get(), nullptr);
    if (rc < 0) break;
    const PCRE2_SIZE* ov = pcre2_get_ovector_pointer(match.get());
    out.emplace_back(text.substr(ov[0], ov[1] - ov[0]));
    start = ov[1] > ov[0] ? ov[1] : ov[1] + 1;
  }
  return out;
}

// Repeatedly merges the lowest-ranked adjacent pair everywhere it occurs.
std::vector<std::string> Tokenizer::Impl::merge(std::vector<std::string> word) const {
  while (word.size() > 1) {
    int64_t best_rank = INT64_MAX;
    size_t best = 0;
    for (size_t i = 0; i + 1 < word.size(); ++i) {
      const auto it = merge_ranks.find(word[i] + " " + word[i + 1]);
      if (it != merge_ranks.end() && it->second < best_rank) {
        best_rank = it->second;
        best = i;
      }
    }
    if (best_rank == INT64_MAX) break;
    const std::string first = word[best], second = word[best + 1];
    std::vector<std::string> merged;
    for (size_t i = 0; i < word.size(); ++i) {
      if (i + 1 < word.size() && word[i] == first && word[i + 1] == second) {
        merged.push_back(first + second);
        ++i;
      } else {
        merged.push_back(word[i]);
      }
    }
    word = std::move(merged);
  }
  return word;
}

std::vector<int64_t> Tokenizer::Impl::bpe(const std::string& piece) const {
  {
    std::lock_guard<std::mutex> lock(cache_mutex);
    const auto it = cache.find(piece);
    if (it != cache.end()) return it->second;
  }
  std::vector<std::string> word;
  for (unsigned char byte : piece) word.push_back(byte_encoder[byte]);
  word.back() += "</w>";
  std::vector<int64_t> ids;
  for (const std::string& symbol : merge(std::move(word))) ids.push_back(encoder.at(symbol));
  std::lock_guard<std::mutex> lock(cache_mutex);
  cache.emplace(piece, ids);
  return ids;
}

Tokenizer::Tokenizer(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

Tokenizer Tokenizer::load(const std::filesystem::path& vocab_gz) {
  std::istringstream lines(read_gzip(vocab_gz));
  std::string line;
  std::getline(lines, line);  // version header
  std::vector<std::pair<std::string, std::string>> merges;
  while (merges.size() < kMergeCount && std::getline(lines, line)) {
    const size_t space = line.find(' ');
    if (space == std::string::npos || space == 0 || space + 1 >= line.size())
      throw ParseError("vocabulary file " + vocab_gz.string() + ": line " + std::to_string(merges.size() + 2) +
                       " is not a BPE merge \"a b\"");
    merges.emplace_back(line.substr(0, space), line.substr(space + 1));
  }
  if (merges.size() < kMergeCount)
    throw ParseError("vocabulary file " + vocab_gz.string() + " holds " + std::to_string(merges.size()) +
                     " merges, CLIP's has " + std::to_string(kMergeCount) + "; use bpe_simple_vocab_16e6.txt.gz");
  auto impl = std::make_shared<Impl>();
  impl->build_vocab(merges);
  impl->compile_pattern();
  return Tokenizer(std::move(impl));
}

std::vector<int64_t> Tokenizer::encode(const std::string& text) const {
  std::vector<int64_t> ids;
  for (const std::string& piece : impl_->pieces(clean_text(text))) {
    const std::vector<int64_t> part = impl_->bpe(piece);
    ids.insert(ids.end(), part.begin(), part.end());
  }
  return ids;
}

TokenizedText Tokenizer::tokenize(const std::string& text, int64_t context_length) const {
  if (context_length < 2) throw ConfigError("context length must be at least 2, got " + std::to_string(context_length));
  TokenizedText out;
  out.ids.push_back(kStartToken);
  const std::vector<int64_t> body = encode(text);
  out.ids.insert(out.ids.end(), body.begin(), body.end());
  out.ids.push_back(kEndToken);
  if (static_cast<int64_t>(out.ids.size()) > context_length) {
    out.ids.resize(context_length);
    out.ids.back() = kEndToken;
    out.truncated = true;
  }
  return out;
}

int64_t Tokenizer::vocab_size() const { return static_cast<int64_t>(impl_->encoder.size()); }

std::string clean_text(const std::string& text) {
  // The decode/encode round trip replaces invalid UTF-8, which PCRE2 needs.
  std::string s = detail::utf8_encode(detail::utf8_decode(text));
  s = detail::html_unescape(detail::html_unescape(s));
  return detail::to_lower(detail::collapse_whitespace(s));
}

}  // namespace r3m::clip
