// Tokenizer: ids equal the reference's on the golden prompts, plus the
// cleaning rules (case, whitespace, HTML entities) and truncation.
#include <gtest/gtest.h>

#include "clip_test_util.h"
#include "r3m/core/errors.h"

namespace r3m::clip {
namespace {

using test::golden;
using test::shared_tokenizer;

TEST(ClipTokenizer, VocabularyHasClipSize) { EXPECT_EQ(shared_tokenizer().vocab_size(), 49408); }

TEST(ClipTokenizer, GoldenPromptsTokenizeExactly) {
  ASSERT_GE(golden()["text"].size(), 10u);
  for (const auto& entry : golden()["text"]) {
    const std::string prompt = entry["prompt"].get<std::string>();
    const TokenizedText t = shared_tokenizer().tokenize(prompt);
    EXPECT_EQ(t.ids, entry["tokens"].get<std::vector<int64_t>>()) << prompt;
    EXPECT_FALSE(t.truncated) << prompt;
  }
}

TEST(ClipTokenizer, CaseWhitespaceAndEntitiesAreNormalized) {
  const Tokenizer& tok = shared_tokenizer();
  EXPECT_EQ(tok.encode("A Red\t\n  CHAIR"), tok.encode("a red chair"));
  EXPECT_EQ(tok.encode("fish &amp; chips"), tok.encode("fish & chips"));
  EXPECT_EQ(tok.encode("fish &amp;amp; chips"), tok.encode("fish & chips"));  // unescaped twice, as the reference
  EXPECT_EQ(tok.encode("&#65;&#x42;"), tok.encode("ab"));
  EXPECT_EQ(tok.encode("CAF\xC3\x89"), tok.encode("caf\xC3\xA9"));  // Unicode lower-casing (É -> é)
  EXPECT_TRUE(tok.encode("   ").empty());
}

TEST(ClipTokenizer, HugeNumericReferencesBecomeReplacementCharacters) {
  // Broke r3m_fuzz_tokenizer's contract (tests/data/fuzz_regressions/tokenizer/):
  // a reference past 2^64 made std::stoul throw std::out_of_range out of
  // encode(). Python's html.unescape gives U+FFFD for anything past U+10FFFF.
  const Tokenizer& tok = shared_tokenizer();
  const std::vector<int64_t> replacement = tok.encode("a \xEF\xBF\xBD b");
  for (const char* text : {"a &#999999999999999999999999; b", "a &#x1FFFFFFFFFFFFFFFFFFFFFFFF; b", "a &#x110000; b",
                           "a &#1114112; b"})
    EXPECT_EQ(tok.encode(text), replacement) << text;
  EXPECT_EQ(tok.encode("&#x10FFFF;&#1114111;").size(), tok.encode("\xF4\x8F\xBF\xBF\xF4\x8F\xBF\xBF").size());
  const std::string checked_in =
      test::read_file(R3M_SOURCE_DIR "/tests/data/fuzz_regressions/tokenizer/numeric_reference_past_2_64.txt");
  ASSERT_FALSE(checked_in.empty());
  EXPECT_NO_THROW(tok.tokenize(checked_in));
}

TEST(ClipTokenizer, PreTokenizerSplitsDigitsAndContractions) {
  const Tokenizer& tok = shared_tokenizer();
  // Digits are single tokens: "1920" is four pieces.
  const std::vector<int64_t> year = tok.encode("1920");
  std::vector<int64_t> digits;
  for (const char* d : {"1", "9", "2", "0"}) digits.push_back(tok.encode(d).at(0));
  EXPECT_EQ(year, digits);
  // "'s" is its own piece, as in the reference pattern.
  const std::vector<int64_t> its = tok.encode("it's");
  ASSERT_EQ(its.size(), 2u);
  EXPECT_EQ(its[1], tok.encode("'s").at(0));
}

TEST(ClipTokenizer, NonAsciiBytesRoundTripThroughByteTable) {
  // Any UTF-8 input tokenizes (every byte has a vocabulary symbol).
  // Includes a lone invalid byte, an encoded surrogate and an overlong "/".
  const std::vector<int64_t> ids =
      shared_tokenizer().encode("\xE6\xBC\xA2\xE5\xAD\x97 \xF0\x9F\x99\x82 \xFF \xED\xA0\x80 \xC0\xAF");
  EXPECT_FALSE(ids.empty());
  for (int64_t id : ids) {
    EXPECT_GE(id, 0);
    EXPECT_LT(id, 49406);
  }
}

TEST(ClipTokenizer, LongPromptIsTruncatedKeepingEndToken) {
  std::string prompt;
  for (int i = 0; i < 100; ++i) prompt += "horse ";
  const TokenizedText t = shared_tokenizer().tokenize(prompt);
  EXPECT_TRUE(t.truncated);
  ASSERT_EQ(t.ids.size(), 77u);
  EXPECT_EQ(t.ids.front(), Tokenizer::kStartToken);
  EXPECT_EQ(t.ids.back(), Tokenizer::kEndToken);
  EXPECT_EQ(t.ids[75], shared_tokenizer().encode("horse").at(0));
}

TEST(ClipTokenizer, PromptFillingContextExactlyIsNotTruncated) {
  std::string prompt;
  for (int i = 0; i < 75; ++i) prompt += "horse ";
  const TokenizedText t = shared_tokenizer().tokenize(prompt);
  EXPECT_FALSE(t.truncated);
  EXPECT_EQ(t.ids.size(), 77u);
}

TEST(ClipTokenizer, MissingOrWrongVocabularyFails) {
  test::TempDir dir;
  EXPECT_THROW(Tokenizer::load(dir / "nope.txt.gz"), FileNotFoundError);
  test::write_file(dir / "short.txt.gz", "header\na b\nc d\n");
  try {
    Tokenizer::load(dir / "short.txt.gz");
    FAIL() << "a two-merge vocabulary loaded";
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("48894"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace r3m::clip
