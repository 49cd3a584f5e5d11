#include "rtls/io/diagnostics.hpp"

#include <gtest/gtest.h>

#include <string>

namespace rtls::io {
namespace {

TEST(Diagnostics, SummaryCountsPerKind) {
  Diagnostics diag;
  EXPECT_EQ(diag.summary(), "no problems");
  diag.report("a.csv", 3, IssueKind::kMalformed, "x");
  diag.report("a.csv", 5, IssueKind::kUnknownAnchor, "y");
  diag.report("a.csv", 9, IssueKind::kMalformed, "z");
  EXPECT_EQ(diag.summary(), "skipped 3 records: 2 malformed, 1 unknown anchor");
  EXPECT_EQ(diag.errors(), 3);
  EXPECT_EQ(diag.count(IssueKind::kMalformed), 2);
  diag.report("", 0, IssueKind::kEpochSplit, "w");
  EXPECT_EQ(diag.summary(), "skipped 3 records: 2 malformed, 1 unknown anchor; 1 warning: 1 epoch split");
  EXPECT_EQ(diag.warnings(), 1);
  EXPECT_EQ(diag.total(), 4);
}

TEST(Diagnostics, IssueText) {
  EXPECT_EQ((Issue{"f.csv", 7, IssueKind::kNonFinite, "m"}).str(), "f.csv:7: non-finite: m");
  EXPECT_EQ((Issue{"f.csv", 0, IssueKind::kCannotOpen, "m"}).str(), "f.csv: cannot open: m");
  EXPECT_EQ((Issue{"", 0, IssueKind::kEpochSplit, "m"}).str(), "epoch split: m");
}

TEST(Diagnostics, StrictThrowsOnErrorsButNotOnWarnings) {
  Diagnostics diag(Policy::kStrict);
  EXPECT_NO_THROW(diag.report("", 0, IssueKind::kEpochSplit, "w"));
  EXPECT_THROW(diag.report("f", 1, IssueKind::kTimeBackwards, "e"), ReadError);
  EXPECT_EQ(diag.count(IssueKind::kTimeBackwards), 1);
}

TEST(Diagnostics, FatalThrowsEvenWhenLenient) {
  Diagnostics diag;
  EXPECT_THROW(diag.report("f", 1, IssueKind::kMissingColumn, "e"), ReadError);
  EXPECT_EQ(diag.summary(), "1 fatal: 1 missing column");
}

TEST(Diagnostics, StoresAtMostMaxButCountsAll) {
  Diagnostics diag;
  int heard = 0;
  diag.set_listener([&](const Issue&) { ++heard; });
  for (int i = 0; i < Diagnostics::kMaxStored + 5; ++i) diag.report("f", i + 1, IssueKind::kMalformed, "m");
  EXPECT_EQ(static_cast<int>(diag.issues().size()), Diagnostics::kMaxStored);
  EXPECT_EQ(diag.count(IssueKind::kMalformed), Diagnostics::kMaxStored + 5);
  EXPECT_EQ(heard, Diagnostics::kMaxStored + 5);
}

TEST(Diagnostics, ExcerptKeepsTextAndUtf8AndEscapesControlBytes) {
  EXPECT_EQ(excerpt("A1"), "A1");
  EXPECT_EQ(excerpt(""), "");
  EXPECT_EQ(excerpt("Tür-\xe2\x82\xac-\xf0\x9f\x93\xa1"), "Tür-\xe2\x82\xac-\xf0\x9f\x93\xa1");
  EXPECT_EQ(excerpt("a\tb\rc\nd\\e"), "a\\tb\\rc\\nd\\\\e");
  EXPECT_EQ(excerpt(std::string_view("\x1b[0m\x00\x7f", 6)), "\\x1b[0m\\x00\\x7f");
  // invalid UTF-8: a lone continuation byte, a truncated sequence, an overlong '/', a surrogate, > U+10FFFF
  EXPECT_EQ(excerpt("\x80|\xe2\x82|\xc0\xaf|\xed\xa0\x80|\xf4\x90\x80\x80"),
            "\\x80|\\xe2\\x82|\\xc0\\xaf|\\xed\\xa0\\x80|\\xf4\\x90\\x80\\x80");
  // valid code points that terminals and editors act on
  EXPECT_EQ(excerpt("\xc2\x9b"
                    "2J \xe2\x80\xae \xe2\x81\xa6 \xe2\x80\xa8 \xef\xbb\xbf"),
            "\\u{009b}2J \\u{202e} \\u{2066} \\u{2028} \\u{feff}");
}

TEST(Diagnostics, ExcerptIsCutAtCharactersAndEscapes) {
  EXPECT_EQ(excerpt("abcdef", 6), "abcdef");
  EXPECT_EQ(excerpt("abcdefg", 6), "abcdef\u2026");
  EXPECT_EQ(excerpt("abcde\x01", 6), "abcde\u2026");             // the 4-byte escape does not fit
  EXPECT_EQ(excerpt("abcd\xc3\xbcx", 6), "abcd\xc3\xbc\u2026");  // "ü" is whole or absent
  EXPECT_EQ(excerpt("abcde\xc3\xbc", 6), "abcde\u2026");
  const std::string big(1 << 20, '\x01');
  const std::string e = excerpt(big);
  EXPECT_LE(e.size(), kExcerptBytes + 3);
  EXPECT_TRUE(e.ends_with("\u2026"));
  EXPECT_TRUE(e.starts_with("\\x01\\x01"));
}

}  // namespace
}  // namespace rtls::io
