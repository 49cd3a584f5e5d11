#include "rtls/io/anchors_io.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace rtls::io {
namespace {

AnchorSet read_text(const std::string& text, Diagnostics& diag) {
  std::istringstream in(text);
  CsvReader reader(in, "anchors.csv", diag);
  return read_anchors(reader);
}

TEST(AnchorsIo, ReadsColumnsByNameWithOptionalDelay) {
  Diagnostics diag;
  const AnchorSet a = read_text("# site\nz,y,x,id,delay,extra\n1,2,3,A0,1e-9,q\n4,5,6,A1,,q\n", diag);
  ASSERT_EQ(a.size(), 2);
  EXPECT_EQ(a[0].id, "A0");
  EXPECT_EQ(a[0].position, Vec3(3, 2, 1));
  EXPECT_EQ(a[0].antenna_delay, 1e-9);
  EXPECT_EQ(a[1].antenna_delay, 0.0);
  EXPECT_TRUE(diag.empty());
}

TEST(AnchorsIo, AnAnchorAtAnotherOnesExactPositionIsKeptAndSaid) {
  Diagnostics diag;
  const AnchorSet a = read_text("id,x,y,z\nA,0,0,3\nB,5,0,3\nC,0,0,3\nD,0,0,3.01\n", diag);
  EXPECT_EQ(a.size(), 4) << "a warning loses nothing";
  ASSERT_EQ(diag.count(IssueKind::kSamePosition), 1);
  EXPECT_EQ(severity(IssueKind::kSamePosition), Severity::kWarning);
  ASSERT_FALSE(diag.issues().empty());
  EXPECT_EQ(diag.issues()[0].line, 4);
  EXPECT_EQ(diag.issues()[0].message, "anchor 'C' is at exactly the position of 'A'");
}

TEST(AnchorsIo, RoundTripIsExact) {
  AnchorSet a;
  a.add({"0", Vec3(0.1, -2.0 / 3.0, 2.7994), 0.0});
  a.add({"tag-room 7", Vec3(1e-12, 12345.678901234, -0.0), 5.1234567890123e-10});
  std::ostringstream out;
  write_anchors(out, a);
  Diagnostics diag;
  const AnchorSet b = read_text(out.str(), diag);
  ASSERT_EQ(b.size(), 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(b[i].id, a[i].id);
    EXPECT_EQ(b[i].position, a[i].position);
    EXPECT_EQ(b[i].antenna_delay, a[i].antenna_delay);
  }
}

TEST(AnchorsIo, DuplicateIdIsReportedAndFirstKept) {
  Diagnostics diag;
  const AnchorSet a = read_text("id,x,y,z\n0,1,1,1\n1,2,2,2\n0,9,9,9\n2,3,3,3\n", diag);
  ASSERT_EQ(a.size(), 3);
  EXPECT_EQ(a.position(*a.find("0")), Vec3(1, 1, 1));
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kDuplicateId);
  EXPECT_EQ(diag.issues()[0].line, 4);
}

TEST(AnchorsIo, DuplicateIdThrowsInStrictMode) {
  Diagnostics diag(Policy::kStrict);
  EXPECT_THROW(read_text("id,x,y,z\n0,1,1,1\n0,9,9,9\n", diag), ReadError);
}

TEST(AnchorsIo, IdWithSemicolonIsInvalid) {
  Diagnostics diag;
  const AnchorSet a = read_text("id,x,y,z\na;b,1,1,1\n", diag);
  EXPECT_EQ(a.size(), 0);
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 1);
}

TEST(AnchorsIo, MissingColumnIsFatal) {
  Diagnostics diag;
  try {
    read_text("id,x,y\n0,1,2\n", diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kMissingColumn);
    EXPECT_EQ(e.issue().line, 1);
    EXPECT_NE(std::string(e.what()).find("'z'"), std::string::npos);
  }
}

}  // namespace
}  // namespace rtls::io
