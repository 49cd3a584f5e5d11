#include "rtls/io/diagnostics.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace rtls::io
