// sanitize_utf8: valid output for any input, cuts on character boundaries within the limit, and
// valid text without a limit passes unchanged.
#include <codex/io/utf8.hpp>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <random>

namespace {

using codex::io::sanitize_utf8;
using codex::io::utf8_sequence_length;

bool valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_sequence_length(s.substr(i));
    if (n == 0) return false;
    i += n;
  }
  return true;
}

TEST(Utf8, ClassifiesSequencesAsTheStandardDoes) {
  EXPECT_EQ(utf8_sequence_length("a"), 1u);
  EXPECT_EQ(utf8_sequence_length("\xC3\xA9"), 2u);          // é
  EXPECT_EQ(utf8_sequence_length("\xE2\x82\xAC"), 3u);      // €
  EXPECT_EQ(utf8_sequence_length("\xF0\x9F\x98\x80"), 4u);  // emoji
  EXPECT_EQ(utf8_sequence_length("\xFF"), 0u);
  EXPECT_EQ(utf8_sequence_length("\x80"), 0u);              // stray continuation
  EXPECT_EQ(utf8_sequence_length("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(utf8_sequence_length("\xE0\x80\xAF"), 0u);      // overlong
  EXPECT_EQ(utf8_sequence_length("\xED\xA0\x80"), 0u);      // surrogate U+D800
  EXPECT_EQ(utf8_sequence_length("\xF4\x90\x80\x80"), 0u);  // beyond U+10FFFF
  EXPECT_EQ(utf8_sequence_length("\xE2\x82"), 0u);          // cut short
}

TEST(Utf8, ReplacesInvalidBytesAndCutsOnCharacterBoundaries) {
  EXPECT_EQ(sanitize_utf8("plain text"), "plain text");
  EXPECT_EQ(sanitize_utf8("a\xFF"
                          "b"),
            "a\xEF\xBF\xBD"
            "b");
  const std::string accents = "\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9\xC3\xA9";  // 5 x é, 10 bytes
  EXPECT_EQ(sanitize_utf8(accents, 10), accents);                        // fits: unchanged
  const std::string cut = sanitize_utf8(accents, 8);  // 2 x é (4 bytes) + "…" (3 bytes) = 7
  EXPECT_EQ(cut, "\xC3\xA9\xC3\xA9\xE2\x80\xA6");
  EXPECT_LE(cut.size(), 8u);
  // The JSON library that writes goal.json accepts what comes out.
  EXPECT_NO_THROW((void)nlohmann::json(sanitize_utf8("\xC3\xA9\xFF\xC3", 3)).dump());
}

TEST(Utf8, AnyBytesComeOutValidAndWithinTheLimit) {
  std::mt19937_64 gen(11);
  for (int t = 0; t < 20000; ++t) {
    std::string s(gen() % 64, '\0');
    for (auto& c : s) c = static_cast<char>(gen() % 256);
    const std::size_t limit = gen() % 48;
    const std::string out = sanitize_utf8(s, limit);
    ASSERT_TRUE(valid_utf8(out));
    ASSERT_LE(out.size(), limit);
    const std::string whole = sanitize_utf8(s);
    ASSERT_TRUE(valid_utf8(whole));
    if (valid_utf8(s)) {
      ASSERT_EQ(whole, s);
    }
    ASSERT_NO_THROW((void)nlohmann::json(out).dump());
  }
}

}  // namespace
