#include "rtls/io/importers.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "rtls/io/anchors_io.hpp"
#include "rtls/io/track_io.hpp"
#include "support/test_support.hpp"

namespace rtls::io {
namespace {

AnchorSet four_anchors() {
  AnchorSet a;
  for (int k = 0; k < 4; ++k) a.add({std::to_string(k), Vec3(k, 0, 2), 0.0});
  return a;
}

CsvHeader header_of(std::string_view text) {
  CsvHeader h;
  std::vector<std::string_view> f;
  split_fields(text, f);
  for (auto s : f) h.names.emplace_back(s);
  return h;
}

TEST(Importers, FormatNamesRoundTrip) {
  for (auto name : format_names()) {
    const auto f = format_from_name(name);
    ASSERT_TRUE(f) << name;
    EXPECT_EQ(format_name(*f), name);
  }
  EXPECT_FALSE(format_from_name("csv"));
}

TEST(Importers, DetectFormatFromHeader) {
  EXPECT_EQ(detect_format(header_of("t,tag,anchor,range")), Format::kRanges);
  EXPECT_EQ(detect_format(header_of("range,anchor,tag,t,sigma,x")), Format::kRanges);
  EXPECT_EQ(detect_format(header_of("t,tag,idA,idB,ddiff,sigma")), Format::kTdoa);
  EXPECT_EQ(detect_format(header_of("t,idA,idB,ddiff")), Format::kUtilTdoa);
  EXPECT_EQ(detect_format(header_of("t,tag,sensor,azimuth,elevation")), Format::kAoa);
  EXPECT_EQ(detect_format(header_of("t,tag,d0,d1,d2,d3")), Format::kBielefeldTwr);
  EXPECT_EQ(detect_format(header_of("t,tag,z,sigma")), Format::kHeights);
  EXPECT_FALSE(detect_format(header_of("t,x,y,z")));
  EXPECT_FALSE(detect_format(header_of("t,x,y,z,tag")));  // a track, not heights
  EXPECT_FALSE(detect_format(header_of("t,z")));          // heights need their tag
  EXPECT_FALSE(detect_format(header_of("tag,anchor,range")));
  EXPECT_FALSE(detect_format(header_of("t,dx,d")));
}

TEST(Importers, UnknownFormatIsFatal) {
  std::istringstream in("t,x,y,z\n0,1,2,3\n");
  Diagnostics diag;
  CsvReader reader(in, "truth.csv", diag);
  try {
    read_measurements(reader, four_anchors());
    FAIL() << "expected ReadError";
  } catch (const ReadError& e) {
    EXPECT_EQ(e.issue().kind, IssueKind::kUnknownFormat);
    EXPECT_EQ(e.issue().line, 1);
  }
}

TEST(Importers, ExplicitFormatWithWrongHeaderIsMissingColumn) {
  std::istringstream in("t,tag,anchor,range\n0,T,0,1\n");
  Diagnostics diag;
  CsvReader reader(in, "r.csv", diag);
  EXPECT_THROW(read_measurements(reader, four_anchors(), Format::kTdoa), ReadError);
  EXPECT_EQ(diag.count(IssueKind::kMissingColumn), 1);
}

TEST(Importers, BielefeldWideRowsBecomeRangesPerAnchor) {
  std::istringstream in(
      "t,tag,d0,d1,d2,d3\n"
      "0.000,0,5.668,3.466,3.841,5.828\n"
      "0.107,0,5.734,,3.855,5.851\n"  // d1 not measured
      "0.2,0,5.7,x,3.8,5.8\n"         // bad row: skipped whole
      "0.3,0,5.7,3.4,3.8,5.8\n");
  Diagnostics diag;
  CsvReader reader(in, "m.ranges.csv", diag);
  const auto recs = read_measurements(reader, four_anchors());
  ASSERT_EQ(recs.size(), 11u);
  EXPECT_EQ(recs[0].range()->anchor, 0);
  EXPECT_EQ(recs[3].range()->anchor, 3);
  EXPECT_EQ(recs[3].range()->range, 5.828);
  EXPECT_EQ(recs[4].t, 0.107);
  EXPECT_EQ(recs[5].range()->anchor, 2);  // d1 absent in the second row
  EXPECT_EQ(recs[7].t, 0.3);
  EXPECT_EQ(recs[7].line, 5);
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].line, 4);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kMalformed);
}

TEST(Importers, BielefeldColumnWithoutAnchorIsReportedOnceAndIgnored) {
  std::istringstream in("t,tag,d0,d1,d7\n0,0,1,2,3\n1,0,1,2,3\n");
  Diagnostics diag;
  CsvReader reader(in, "w.csv", diag);
  const auto recs = read_bielefeld_twr(reader, four_anchors());
  EXPECT_EQ(recs.size(), 4u);
  ASSERT_EQ(diag.issues().size(), 1u);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kUnknownAnchor);
  EXPECT_EQ(diag.issues()[0].line, 1);
}

TEST(Importers, DatasetFiles) {
  const auto u = dataset_files("/d/util/0425-traj1.tdoa.csv", Format::kUtilTdoa);
  EXPECT_EQ(u.anchors, "/d/util/anchors.csv");
  EXPECT_EQ(u.truth, "/d/util/0425-traj1.gt.csv");
  const auto b = dataset_files("/d/lab/m2r.ranges.csv", Format::kBielefeldTwr);
  EXPECT_EQ(b.anchors, "/d/lab/anchors.csv");
  EXPECT_EQ(b.truth, "/d/lab/m2r.vicon.csv");
  EXPECT_TRUE(dataset_files("/d/x.csv", Format::kRanges).truth.empty());
}

TEST(ImportersRealData, BielefeldM2r) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto files = dataset_files(data / "bielefeld-twr" / "lab" / "m2r.ranges.csv", Format::kBielefeldTwr);
  Diagnostics diag(Policy::kStrict);
  const AnchorSet anchors = read_anchors(files.anchors, diag);
  ASSERT_EQ(anchors.size(), 4);
  EXPECT_EQ(anchors.position(*anchors.find("2")), Vec3(5.55, 5.69, 2.7994));
  const auto recs = read_measurements(files.measurements, anchors, diag);  // auto-detected
  EXPECT_EQ(recs.size(), 4u * 690u);
  EXPECT_EQ(recs.front().range()->range, 5.668);
  EXPECT_EQ(recs.back().line, 691);
  const auto truth = read_track(files.truth, diag);
  EXPECT_EQ(truth.size(), 12520u);
  EXPECT_EQ(truth.front().t, -3.092642);
  EXPECT_TRUE(diag.empty()) << diag.summary();
}

TEST(ImportersRealData, UtilTraj1) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto files = dataset_files(data / "util-tdoa" / "0425-traj1.tdoa.csv", Format::kUtilTdoa);
  Diagnostics diag(Policy::kStrict);
  const AnchorSet anchors = read_anchors(files.anchors, diag);
  ASSERT_EQ(anchors.size(), 8);
  const auto recs = read_measurements(files.measurements, anchors, diag, Format::kUtilTdoa);
  ASSERT_EQ(recs.size(), 16571u);  // README table
  EXPECT_EQ(recs.front().tag, "0");
  EXPECT_EQ(recs.front().t, 0.001401);
  ASSERT_TRUE(recs.front().tdoa());
  EXPECT_EQ(anchors[recs.front().tdoa()->anchor_a].id, "1");
  EXPECT_EQ(anchors[recs.front().tdoa()->anchor_b].id, "3");
  EXPECT_EQ(recs.front().tdoa()->ddiff, -1.562357);
  EXPECT_EQ(count_records(recs).tdoas, 16571);
  // Auto-detection gives the same.
  EXPECT_EQ(read_measurements(files.measurements, anchors, diag).size(), 16571u);
  const auto truth = read_track(files.truth, diag);
  EXPECT_EQ(truth.size(), 12552u);
  EXPECT_TRUE(diag.empty()) << diag.summary();
}

}  // namespace
}  // namespace rtls::io
