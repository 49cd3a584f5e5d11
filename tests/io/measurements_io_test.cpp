#include "rtls/io/measurements_io.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace rtls::io {
namespace {

AnchorSet three_anchors() {
  AnchorSet a;
  a.add({"A0", Vec3(0, 0, 2), 0.0});
  a.add({"A1", Vec3(5, 0, 2), 0.0});
  a.add({"A2", Vec3(0, 5, 2), 0.0});
  return a;
}

enum class Kind { kRanges, kTdoa, kAoa, kHeights };

std::vector<MeasRecord> read_text(Kind kind, const std::string& text, Diagnostics& diag) {
  std::istringstream in(text);
  CsvReader reader(in, "m.csv", diag);
  const AnchorSet anchors = three_anchors();
  switch (kind) {
    case Kind::kRanges:
      return read_ranges(reader, anchors);
    case Kind::kTdoa:
      return read_tdoas(reader, anchors);
    case Kind::kAoa:
      return read_aoas(reader, anchors);
    case Kind::kHeights:
      return read_heights(reader);
  }
  return {};
}

TEST(MeasurementsIo, RangesRoundTrip) {
  const AnchorSet anchors = three_anchors();
  std::vector<MeasRecord> recs;
  recs.push_back({0.1, "T1", RangeMeas{0, 3.14159265358979, 0.05}, 0});
  recs.push_back({0.1, "T1", RangeMeas{2, 1.0 / 3.0, 0.0}, 0});
  recs.push_back({0.2, "T2", RangeMeas{1, 7.25, 0.1}, 0});
  std::ostringstream out;
  write_ranges(out, recs, anchors);
  Diagnostics diag;
  const auto back = read_text(Kind::kRanges, out.str(), diag);
  ASSERT_EQ(back.size(), recs.size());
  EXPECT_TRUE(diag.empty());
  for (size_t i = 0; i < recs.size(); ++i) {
    ASSERT_TRUE(back[i].range());
    EXPECT_EQ(back[i].t, recs[i].t);
    EXPECT_EQ(back[i].tag, recs[i].tag);
    EXPECT_EQ(back[i].range()->anchor, recs[i].range()->anchor);
    EXPECT_EQ(back[i].range()->range, recs[i].range()->range);
    EXPECT_EQ(back[i].range()->sigma, recs[i].range()->sigma);
    EXPECT_EQ(back[i].line, static_cast<int>(i) + 2);
  }
}

TEST(MeasurementsIo, TdoaRoundTrip) {
  const AnchorSet anchors = three_anchors();
  std::vector<MeasRecord> recs;
  recs.push_back({12.000001, "0", TdoaMeas{0, 1, -1.562357, 0.0}, 0});
  recs.push_back({12.5, "0", TdoaMeas{2, 0, 0.1 + 0.2, 0.15}, 0});
  std::ostringstream out;
  write_tdoas(out, recs, anchors);
  Diagnostics diag;
  const auto back = read_text(Kind::kTdoa, out.str(), diag);
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < recs.size(); ++i) {
    ASSERT_TRUE(back[i].tdoa());
    EXPECT_EQ(back[i].t, recs[i].t);
    EXPECT_EQ(back[i].tdoa()->anchor_a, recs[i].tdoa()->anchor_a);
    EXPECT_EQ(back[i].tdoa()->anchor_b, recs[i].tdoa()->anchor_b);
    EXPECT_EQ(back[i].tdoa()->ddiff, recs[i].tdoa()->ddiff);
    EXPECT_EQ(back[i].tdoa()->sigma, recs[i].tdoa()->sigma);
  }
}

TEST(MeasurementsIo, AoaRoundTrip) {
  const AnchorSet anchors = three_anchors();
  std::vector<MeasRecord> recs;
  recs.push_back({1.0, "t", AoaMeas{1, -2.5, 1.2, 0.01}, 0});
  recs.push_back({1.0, "t", AoaMeas{2, 3.0, 0.3, 0.0}, 0});
  std::ostringstream out;
  write_aoas(out, recs, anchors);
  Diagnostics diag;
  const auto back = read_text(Kind::kAoa, out.str(), diag);
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < recs.size(); ++i) {
    ASSERT_TRUE(back[i].aoa());
    EXPECT_EQ(back[i].aoa()->sensor, recs[i].aoa()->sensor);
    EXPECT_EQ(back[i].aoa()->azimuth, recs[i].aoa()->azimuth);
    EXPECT_EQ(back[i].aoa()->elevation, recs[i].aoa()->elevation);
    EXPECT_EQ(back[i].aoa()->sigma, recs[i].aoa()->sigma);
  }
}

TEST(MeasurementsIo, HeightsRoundTrip) {
  std::vector<MeasRecord> recs;
  recs.push_back({0.5, "T1", HeightMeas{1.0 / 3.0, 0.2}, 0});
  recs.push_back({0.5, "T1", RangeMeas{0, 2.0, 0.0}, 0});  // not a height: not written
  recs.push_back({0.6, "T2", HeightMeas{-2.75, 0.0}, 0});
  std::ostringstream out;
  write_heights(out, recs);
  EXPECT_EQ(out.str().substr(0, out.str().find('\n')), "t,tag,z,sigma");
  Diagnostics diag;
  const auto back = read_text(Kind::kHeights, out.str(), diag);
  EXPECT_TRUE(diag.empty()) << diag.summary();
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].tag, "T1");
  EXPECT_EQ(back[0].height()->z, 1.0 / 3.0);
  EXPECT_EQ(back[0].height()->sigma, 0.2);
  EXPECT_EQ(back[1].t, 0.6);
  EXPECT_EQ(back[1].height()->z, -2.75);
  EXPECT_EQ(back[1].height()->sigma, 0.0);  // 0 = the default height sigma
}

TEST(MeasurementsIo, WritersIgnoreOtherKinds) {
  std::vector<MeasRecord> recs;
  recs.push_back({1.0, "t", AoaMeas{1, 0.0, 1.0, 0.0}, 0});
  recs.push_back({1.0, "t", RangeMeas{0, 2.0, 0.0}, 0});
  std::ostringstream out;
  write_ranges(out, recs, three_anchors());
  EXPECT_EQ(out.str(), "t,tag,anchor,range,sigma\n1,t,A0,2,0\n");
}

// One bad line (line 4) between good ones: exactly one diagnostic at 4, every good record read.
struct BadLine {
  Kind kind;
  std::string line;
  IssueKind expected;
  std::string name;
};

std::string good_file(Kind kind, const std::string& bad) {
  switch (kind) {
    case Kind::kRanges:
      return "t,tag,anchor,range,sigma\n0.1,T,A0,1.0,0.1\n0.2,T,A1,2.0,\n" + bad + "\n0.3,T,A2,3.0,0.1\n";
    case Kind::kTdoa:
      return "t,tag,idA,idB,ddiff\n0.1,T,A0,A1,0.5\n0.2,T,A1,A2,-0.5\n" + bad + "\n0.3,T,A2,A0,0.25\n";
    case Kind::kAoa:
      return "t,tag,sensor,azimuth,elevation\n0.1,T,A0,0.5,1.0\n0.2,T,A1,-0.5,1.2\n" + bad +
             "\n0.3,T,A2,2,0.5\n";
    case Kind::kHeights:
      return "t,tag,z,sigma\n0.1,T,1.2,0.3\n0.2,T,1.25,\n" + bad + "\n0.3,T,1.3,0.3\n";
  }
  return {};
}

class BadInput : public ::testing::TestWithParam<BadLine> {};

TEST_P(BadInput, ReportedAtItsLineAndTheRestIsRead) {
  const BadLine& c = GetParam();
  Diagnostics diag;
  const auto recs = read_text(c.kind, good_file(c.kind, c.line), diag);
  EXPECT_EQ(recs.size(), 3u);
  ASSERT_EQ(diag.issues().size(), 1u) << diag.summary();
  const Issue& issue = diag.issues()[0];
  EXPECT_EQ(issue.kind, c.expected) << issue.str();
  EXPECT_EQ(issue.line, 4);
  EXPECT_EQ(issue.str().rfind("m.csv:4: ", 0), 0u) << issue.str();
  EXPECT_EQ(diag.errors(), 1);
  EXPECT_EQ(recs.back().t, 0.3);
  EXPECT_EQ(recs.back().line, 5);
}

TEST_P(BadInput, StrictModeStopsAtTheBadLine) {
  const BadLine& c = GetParam();
  Diagnostics diag(Policy::kStrict);
  try {
    read_text(c.kind, good_file(c.kind, c.line), diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, c.expected);
    EXPECT_EQ(e.issue().line, 4);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadInput,
    ::testing::Values(
        BadLine{Kind::kRanges, "0.25,T,A0", IssueKind::kMalformed, "RangeTooFewFields"},
        BadLine{Kind::kRanges, "0.25,T,A0,1,0.1,9", IssueKind::kMalformed, "RangeTooManyFields"},
        BadLine{Kind::kRanges, "0.25,T,A0,abc,", IssueKind::kMalformed, "RangeNotANumber"},
        BadLine{Kind::kRanges, "0.25x,T,A0,1,", IssueKind::kMalformed, "TimeNotANumber"},
        BadLine{Kind::kRanges, "0.25,,A0,1,", IssueKind::kMalformed, "EmptyTag"},
        BadLine{Kind::kRanges, "0.25,T,A9,1,", IssueKind::kUnknownAnchor, "RangeUnknownAnchor"},
        BadLine{Kind::kRanges, "0.25,T,A0,nan,", IssueKind::kNonFinite, "RangeNaN"},
        BadLine{Kind::kRanges, "inf,T,A0,1,", IssueKind::kNonFinite, "TimeInf"},
        BadLine{Kind::kRanges, "0.25,T,A0,1,-inf", IssueKind::kNonFinite, "SigmaInf"},
        BadLine{Kind::kRanges, "0.25,T,A0,1,-0.1", IssueKind::kInvalidValue, "NegativeSigma"},
        BadLine{Kind::kRanges, "0.15,T,A0,1,", IssueKind::kTimeBackwards, "RangeBackwards"},
        BadLine{Kind::kTdoa, "0.25,T,A0,A1", IssueKind::kMalformed, "TdoaTooFewFields"},
        BadLine{Kind::kTdoa, "0.25,T,A0,A1,0.5m", IssueKind::kMalformed, "TdoaNotANumber"},
        BadLine{Kind::kTdoa, "0.25,T,A0,B7,0.5", IssueKind::kUnknownAnchor, "TdoaUnknownB"},
        BadLine{Kind::kTdoa, "0.25,T,X,A1,0.5", IssueKind::kUnknownAnchor, "TdoaUnknownA"},
        BadLine{Kind::kTdoa, "0.25,T,A1,A1,0.5", IssueKind::kInvalidValue, "TdoaSameAnchor"},
        BadLine{Kind::kTdoa, "0.25,T,A0,A1,NaN", IssueKind::kNonFinite, "TdoaNaN"},
        BadLine{Kind::kTdoa, "0.1,T,A0,A1,0.5", IssueKind::kTimeBackwards, "TdoaBackwards"},
        BadLine{Kind::kAoa, "0.25,T,A0,0.5", IssueKind::kMalformed, "AoaTooFewFields"},
        BadLine{Kind::kAoa, "0.25,T,S1,0.5,1", IssueKind::kUnknownAnchor, "AoaUnknownSensor"},
        BadLine{Kind::kAoa, "0.25,T,A0,0.5,inf", IssueKind::kNonFinite, "AoaInf"},
        BadLine{Kind::kAoa, "0.19,T,A0,0.5,1", IssueKind::kTimeBackwards, "AoaBackwards"},
        BadLine{Kind::kHeights, "0.25,T", IssueKind::kMalformed, "HeightTooFewFields"},
        BadLine{Kind::kHeights, "0.25,T,1.2m,", IssueKind::kMalformed, "HeightNotANumber"},
        BadLine{Kind::kHeights, "0.25,T,nan,", IssueKind::kNonFinite, "HeightNaN"},
        BadLine{Kind::kHeights, "0.25,T,1.2,-0.5", IssueKind::kInvalidValue, "HeightNegativeSigma"},
        BadLine{Kind::kHeights, "0.15,T,1.2,", IssueKind::kTimeBackwards, "HeightBackwards"}),
    [](const ::testing::TestParamInfo<BadLine>& p) { return p.param.name; });

TEST(MeasurementsIo, ManyProblemsInOneFileAreAllReportedAndSummarised) {
  const std::string text =
      "# ranges\n"            // 1
      "t,tag,anchor,range\n"  // 2
      "1.0,T,A0,1\n"          // 3
      "1.0,T,A1\n"            // 4 malformed
      "\n"                    // 5
      "1.0,U,A1,2\n"          // 6 another tag
      "1.1,T,A7,1\n"          // 7 unknown anchor
      "0.5,U,A1,2\n"          // 8 backwards for U
      "0.9,T,A2,1\n"          // 9 backwards for T
      "1.2,T,A0,x\n"          // 10 malformed
      "1.2,T,A1,3\n";         // 11
  Diagnostics diag;
  const auto recs = read_text(Kind::kRanges, text, diag);
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(recs[2].line, 11);
  ASSERT_EQ(diag.issues().size(), 5u);
  const std::vector<int> lines{4, 7, 8, 9, 10};
  for (size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(diag.issues()[i].line, lines[i]);
  EXPECT_EQ(diag.summary(), "skipped 5 records: 2 malformed, 1 unknown anchor, 2 time backwards");
}

TEST(MeasurementsIo, DifferentTagsMayInterleaveInTime) {
  Diagnostics diag;
  const auto recs = read_text(Kind::kRanges, "t,tag,anchor,range\n2,T,A0,1\n1,U,A0,1\n2,U,A0,1\n", diag);
  EXPECT_EQ(recs.size(), 3u);
  EXPECT_TRUE(diag.empty());
}

TEST(MeasurementsIo, MissingRequiredColumnIsFatalEvenWhenLenient) {
  Diagnostics diag;
  try {
    read_text(Kind::kTdoa, "# x\nt,tag,idA,ddiff\n0,T,A0,1\n", diag);
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kMissingColumn);
    EXPECT_EQ(e.issue().line, 2);
    EXPECT_EQ(std::string(e.what()),
              "m.csv:2: missing column: required column 'idB' missing (header: t,tag,idA,ddiff)");
  }
  EXPECT_THROW(read_text(Kind::kRanges, "t,anchor,range\n", diag), ReadError);  // tag is required natively
}

TEST(MeasurementsIo, TdoaDefaultTagWhenNoTagColumn) {
  std::istringstream in("t,idA,idB,ddiff\n0.5,A0,A1,0.25\n");
  Diagnostics diag;
  CsvReader reader(in, "u.csv", diag);
  const auto recs = read_tdoas(reader, three_anchors(), "0");
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].tag, "0");
}

}  // namespace
}  // namespace rtls::io
