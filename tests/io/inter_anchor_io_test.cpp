#include "rtls/io/inter_anchor_io.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace rtls::io {
namespace {

std::vector<InterAnchorRange> read_text(const std::string& text, Diagnostics& diag) {
  std::istringstream in(text);
  CsvReader reader(in, "inter_anchor.csv", diag);
  return read_inter_anchor(reader);
}

TEST(InterAnchorIo, ReadsRepeatedPairsWithOptionalColumns) {
  Diagnostics diag;
  const auto r = read_text("range,idB,idA\n2.5,B,A\n2.51,A,B\n", diag);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].a, "A");
  EXPECT_EQ(r[0].b, "B");
  EXPECT_EQ(r[0].range, 2.5);
  EXPECT_EQ(r[0].sigma, 0.0);
  EXPECT_EQ(r[1].a, "B");
  EXPECT_TRUE(diag.empty());
}

TEST(InterAnchorIo, RoundTripIsExact) {
  std::vector<InterAnchorRange> a = {{"0", "1", 2.0 / 3.0, 0.05, 1.25}, {"x y", "z", 1e-9, 0.0, 0.0}};
  std::ostringstream out;
  write_inter_anchor(out, a);
  Diagnostics diag;
  const auto b = read_text(out.str(), diag);
  ASSERT_EQ(b.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(b[i].a, a[i].a);
    EXPECT_EQ(b[i].b, a[i].b);
    EXPECT_EQ(b[i].range, a[i].range);
    EXPECT_EQ(b[i].sigma, a[i].sigma);
    EXPECT_EQ(b[i].t, a[i].t);
  }
  EXPECT_TRUE(diag.empty());
}

TEST(InterAnchorIo, BadRowsAreReportedWithLineAndKindAndSkipped) {
  Diagnostics diag;
  const auto r = read_text(
      "idA,idB,range,sigma\n"
      "A,A,1,\n"         // line 2: same anchor twice
      "A,B,-1,\n"        // line 3: negative
      "A,B,nan,\n"       // line 4: non-finite
      "A,B,1,0\n"        // line 5: sigma 0 given
      "A,B,1\n"          // line 6: too few fields
      "A,C,3.5,0.02\n",  // line 7: good
      diag);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].b, "C");
  ASSERT_EQ(diag.issues().size(), 5u);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kInvalidValue);
  EXPECT_EQ(diag.issues()[0].line, 2);
  EXPECT_EQ(diag.issues()[1].kind, IssueKind::kInvalidValue);
  EXPECT_EQ(diag.issues()[2].kind, IssueKind::kNonFinite);
  EXPECT_EQ(diag.issues()[3].kind, IssueKind::kInvalidValue);
  EXPECT_EQ(diag.issues()[4].kind, IssueKind::kMalformed);
  EXPECT_EQ(diag.issues()[4].line, 6);
}

TEST(InterAnchorIo, MissingRangeColumnIsFatal) {
  Diagnostics diag;
  EXPECT_THROW(read_text("idA,idB\nA,B\n", diag), ReadError);
}

}  // namespace
}  // namespace rtls::io
