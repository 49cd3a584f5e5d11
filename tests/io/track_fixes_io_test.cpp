#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "rtls/io/fixes_io.hpp"
#include "rtls/io/track_io.hpp"

namespace rtls::io {
namespace {

std::vector<eval::TrackPoint> track_of(const std::string& text, Diagnostics& diag,
                                       const TrackColumns& c = {}) {
  std::istringstream in(text);
  CsvReader reader(in, "track.csv", diag);
  return read_track(reader, c);
}

std::vector<Fix> fixes_of(const std::string& text, Diagnostics& diag) {
  std::istringstream in(text);
  CsvReader reader(in, "fixes.csv", diag);
  return read_fixes(reader);
}

TEST(TrackIo, RoundTripTaggedAndUntagged) {
  for (const bool tagged : {false, true}) {
    std::vector<eval::TrackPoint> pts{{0.5, tagged ? "a" : "", Vec3(1.0 / 3.0, -2.5, 0.55)},
                                      {0.75, tagged ? "b" : "", Vec3(1e-9, 2, kNaN)}};
    std::ostringstream out;
    write_track(out, pts);
    EXPECT_EQ(out.str().rfind(tagged ? "t,tag,x,y,z\n" : "t,x,y,z\n", 0), 0u);
    Diagnostics diag;
    const auto back = track_of(out.str(), diag);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_TRUE(diag.empty()) << diag.summary();
    EXPECT_EQ(back[0].p, pts[0].p);
    EXPECT_EQ(back[0].tag, pts[0].tag);
    EXPECT_EQ(back[1].p.head<2>(), pts[1].p.head<2>());
    EXPECT_TRUE(std::isnan(back[1].p.z()));
  }
}

TEST(TrackIo, ExtraColumnsAndTruthLikeFiles) {
  Diagnostics diag;
  const auto pts = track_of("t,x,y,z,qx,qy,qz,qw\n0.000343,1.496,0.037,0.029,0,0,0,1\n", diag);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].p, Vec3(1.496, 0.037, 0.029));
  EXPECT_EQ(pts[0].tag, "");
}

TEST(TrackIo, AFixesFileGivesItsCovarianceAndFlags) {
  Diagnostics diag;
  const auto pts = track_of(
      "t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,flags\n"
      "0.1,T,1,2,3,0.04,0.01,0.002,0.09,0.003,0.16,gated|reinitialised\n"
      "0.2,T,1,2,3,nan,nan,nan,nan,nan,nan,\n"
      "0.3,T,1,2,3,0.04,0,0,0.04,0,0.04,gated|bogus\n",
      diag);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_DOUBLE_EQ(pts[0].cov(0, 1), 0.01);
  EXPECT_DOUBLE_EQ(pts[0].cov(1, 0), 0.01);
  EXPECT_DOUBLE_EQ(pts[0].cov(2, 1), 0.003);
  EXPECT_DOUBLE_EQ(pts[0].cov(2, 2), 0.16);
  EXPECT_EQ(pts[0].flags, fix_flag::kGated | fix_flag::kReinitialised);
  EXPECT_TRUE(pts[1].cov.array().isNaN().all());  // a fix without covariance stays a scored point
  EXPECT_EQ(pts[1].flags, 0u);
  ASSERT_EQ(diag.issues().size(), 1u);  // the unknown flag, named with its line
  EXPECT_NE(diag.issues()[0].message.find("unknown flag in 'flags': gated|bogus"), std::string::npos);
  EXPECT_EQ(diag.issues()[0].line, 4);
  // The field is quoted safely (the fuzzer's find: a control byte in an unknown flag name).
  Diagnostics d2;
  track_of(std::string("t,x,y,z,flags\n0,1,2,3,gated|\x01x\n"), d2);
  ASSERT_EQ(d2.issues().size(), 1u);
  EXPECT_NE(d2.issues()[0].message.find("gated|\\x01x"), std::string::npos) << d2.issues()[0].message;
  // A plain track has no covariance: NaN, flags 0.
  const auto plain = track_of("t,x,y,z\n0,1,2,3\n", diag);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_TRUE(plain[0].cov.array().isNaN().all());
}

TEST(TrackIo, CustomColumnsWithoutZ) {
  Diagnostics diag;
  const auto pts = track_of("t,ekf_x,ekf_y,ukf_x\n0.1,1,2,3\n", diag, {.x = "ekf_x", .y = "ekf_y"});
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].p.x(), 1.0);
  EXPECT_TRUE(std::isnan(pts[0].p.z()));
}

TEST(TrackIo, BadRowsReported) {
  Diagnostics diag;
  const auto pts = track_of("t,x,y,z\n0,1,1,1\n1,nan,1,1\n2,1,1,inf\n-0.5,1,1,1\n3,1,1\n4,1,1,1\n", diag);
  EXPECT_EQ(pts.size(), 2u);
  ASSERT_EQ(diag.issues().size(), 4u);
  EXPECT_EQ(diag.issues()[0].kind, IssueKind::kNonFinite);
  EXPECT_EQ(diag.issues()[0].line, 3);
  EXPECT_EQ(diag.issues()[1].kind, IssueKind::kNonFinite);
  EXPECT_EQ(diag.issues()[2].kind, IssueKind::kTimeBackwards);
  EXPECT_EQ(diag.issues()[2].line, 5);
  EXPECT_EQ(diag.issues()[3].kind, IssueKind::kMalformed);
}

Fix sample_fix() {
  Fix f;
  f.t = 1234.567891;
  f.tag = "T1";
  f.p = {1.0 / 3.0, 2.0, -0.5};
  f.cov << 0.01, 0.002, 0.0, 0.002, 0.02, 1e-5, 0.0, 1e-5, 0.09;
  f.method = Method::kAoaMidpoint;
  f.n_meas = 7;
  f.residual = 0.0123456789;
  f.iterations = 5;
  f.flags = fix_flag::kAmbiguous | fix_flag::kOutsideHull;
  f.anchors = {"A0", "A3", "7"};
  return f;
}

TEST(FixesIo, HeaderIsTheDocumentedOne) {
  std::ostringstream out;
  write_fixes(out, {});
  EXPECT_EQ(out.str(),
            "t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags,iterations,anchors\n");
}

TEST(FixesIo, RowText) {
  std::ostringstream out;
  write_fix(out, sample_fix());
  EXPECT_EQ(
      out.str(),
      "1234.567891,T1,0.3333333333333333,2,-0.5,0.01,0.002,0,0.02,1e-05,0.09,aoa-midpoint,7,0.0123456789,"
      "ambiguous|outside_hull,5,A0;A3;7\n");
}

TEST(FixesIo, RoundTripIsExact) {
  Fix clean = sample_fix();
  clean.flags = 0;
  clean.anchors.clear();
  clean.cov = nan_mat3();
  clean.residual = kNaN;
  clean.method = Method::kGn;
  const std::vector<Fix> fixes{sample_fix(), clean};
  std::ostringstream out;
  write_fixes(out, fixes);
  Diagnostics diag;
  const auto back = fixes_of(out.str(), diag);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(diag.empty()) << diag.summary();
  const Fix& a = back[0];
  const Fix& e = fixes[0];
  EXPECT_EQ(a.t, e.t);
  EXPECT_EQ(a.tag, e.tag);
  EXPECT_EQ(a.p, e.p);
  EXPECT_EQ(a.cov, e.cov);
  EXPECT_EQ(a.method, e.method);
  EXPECT_EQ(a.n_meas, e.n_meas);
  EXPECT_EQ(a.residual, e.residual);
  EXPECT_EQ(a.iterations, e.iterations);
  EXPECT_EQ(a.flags, e.flags);
  EXPECT_EQ(a.anchors, e.anchors);
  EXPECT_EQ(back[1].flags, 0u);
  EXPECT_TRUE(back[1].anchors.empty());
  EXPECT_TRUE(back[1].cov.array().isNaN().all());
  EXPECT_TRUE(std::isnan(back[1].residual));
  EXPECT_EQ(back[1].method, Method::kGn);
}

TEST(FixesIo, FixFilesReadAsTracks) {
  std::ostringstream out;
  write_fixes(out, std::vector<Fix>{sample_fix()});
  Diagnostics diag;
  const auto pts = track_of(out.str(), diag);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_EQ(pts[0].tag, "T1");
  EXPECT_EQ(pts[0].p, sample_fix().p);
}

TEST(FixesIo, BadRowsReported) {
  const std::string text =
      "t,tag,x,y,z,method,n_meas,flags\n"
      "1,T,0,0,0,gn,4,\n"
      "2,T,0,0,0,magic,4,\n"    // unknown method
      "3,T,0,0,0,lm,4.5,\n"     // non-integer count
      "4,T,0,0,0,lm,4,weird\n"  // unknown flag
      "5,T,0,0,0,lm,4,clamped|fallback\n";
  Diagnostics diag;
  const auto fixes = fixes_of(text, diag);
  ASSERT_EQ(fixes.size(), 2u);
  EXPECT_EQ(fixes[1].flags, fix_flag::kClamped | fix_flag::kFallback);
  EXPECT_EQ(diag.count(IssueKind::kMalformed), 3);
  ASSERT_EQ(diag.issues().size(), 3u);
  EXPECT_EQ(diag.issues()[0].line, 3);
  EXPECT_EQ(diag.issues()[1].line, 4);
  EXPECT_EQ(diag.issues()[2].line, 5);
}

TEST(FixesIo, MissingMethodColumnIsFatal) {
  Diagnostics diag;
  EXPECT_THROW(fixes_of("t,tag,x,y,z\n1,T,0,0,0\n", diag), ReadError);
}

}  // namespace
}  // namespace rtls::io
