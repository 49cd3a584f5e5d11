// core/utf8: the one UTF-8 decoder, against the boundaries of RFC 3629.
#include "rtls/core/utf8.hpp"

#include <gtest/gtest.h>

#include <string>

namespace rtls {
namespace {

size_t seq(std::string_view s) {
  char32_t cp = 0;
  return utf8_sequence(s, cp);
}

char32_t code_point(std::string_view s) {
  char32_t cp = 0;
  EXPECT_GT(utf8_sequence(s, cp), 0u) << s;
  return cp;
}

TEST(Utf8, SequenceLengthsAndCodePointsAtTheBoundaries) {
  EXPECT_EQ(seq(""), 0u);
  EXPECT_EQ(seq("A"), 1u);
  EXPECT_EQ(code_point("A"), U'A');
  EXPECT_EQ(seq(std::string(1, '\0')), 1u);
  EXPECT_EQ(seq("\x7f"), 1u);
  EXPECT_EQ(code_point("\xc2\x80"), 0x80u);        // first two-byte
  EXPECT_EQ(code_point("\xdf\xbf"), 0x7ffu);       // last two-byte
  EXPECT_EQ(code_point("\xe0\xa0\x80"), 0x800u);   // first three-byte
  EXPECT_EQ(code_point("\xed\x9f\xbf"), 0xd7ffu);  // just below the surrogates
  EXPECT_EQ(code_point("\xee\x80\x80"), 0xe000u);  // just above them
  EXPECT_EQ(code_point("\xef\xbf\xbf"), 0xffffu);
  EXPECT_EQ(code_point("\xf0\x90\x80\x80"), 0x10000u);
  EXPECT_EQ(code_point("\xf4\x8f\xbf\xbf"), 0x10ffffu);  // the last code point
  EXPECT_EQ(seq("\xe2\x82\xac rest"), 3u);               // only the first sequence
}

TEST(Utf8, IllFormedSequencesAreRefused) {
  for (const char* bad : {"\x80", "\xbf", "\xc0\x80", "\xc1\xbf", "\xc2", "\xc2\x41", "\xe0\x80\x80",
                          "\xe0\x9f\xbf", "\xed\xa0\x80", "\xed\xbf\xbf", "\xe2\x82", "\xf0\x80\x80\x80",
                          "\xf0\x8f\xbf\xbf", "\xf4\x90\x80\x80", "\xf5\x80\x80\x80", "\xff", "\xfe"})
    EXPECT_EQ(seq(bad), 0u) << ::testing::PrintToString(std::string(bad));
}

TEST(Utf8, WholeTexts) {
  EXPECT_TRUE(valid_utf8(""));
  EXPECT_TRUE(valid_utf8("tag-7 \xe2\x82\xac \xf0\x9f\x94\xa5"));
  EXPECT_TRUE(valid_utf8(std::string("a\0b", 3)));
  EXPECT_FALSE(valid_utf8("ok\xff"));
  EXPECT_FALSE(valid_utf8("\xe2\x82"));   // cut at the end
  EXPECT_FALSE(valid_utf8("T\xff\xfe"));  // the binary-wire tag of issue 13
}

}  // namespace
}  // namespace rtls
