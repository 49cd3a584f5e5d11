// End-to-end tests of `rtls solve` and `rtls eval` through the real binary: exact answers, every kind of
// bad input, strict mode, and the real Bielefeld and UTIL logs against their ground truth.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_support.hpp"
#include "rtls/core/types.hpp"

namespace rtls::test {
namespace {

const char* kAnchors = "id,x,y,z\nA,0,0,3\nB,10,0,0.5\nC,10,8,3\nD,0,8,0.5\nE,5,0,3\n";

// Exact ranges from (4, 3, 1.2) to the anchors above, two epochs.
std::string exact_ranges() {
  const double p[3] = {4, 3, 1.2};
  const double a[5][3] = {{0, 0, 3}, {10, 0, 0.5}, {10, 8, 3}, {0, 8, 0.5}, {5, 0, 3}};
  const char* ids = "ABCDE";
  std::ostringstream s;
  s.precision(12);
  s << "t,tag,anchor,range\n";
  for (double t : {0.0, 0.1})
    for (int i = 0; i < 5; ++i) {
      const double dx = p[0] - a[i][0], dy = p[1] - a[i][1], dz = p[2] - a[i][2];
      s << t << ",T1," << ids[i] << "," << std::sqrt(dx * dx + dy * dy + dz * dz) << "\n";
    }
  return s.str();
}

TEST(SolveCli, ExactRangesGiveExactFixesWithTheDocumentedHeader) {
  const auto anchors = write_file("anchors5.csv", kAnchors);
  const auto ranges = write_file("exact_ranges.csv", exact_ranges());
  for (const char* method : {"gn", "lm", "ls", "wls", "robust", "trilateration"}) {
    const auto r = run_rtls(
        "solve --anchors " + anchors.string() + " --input " + ranges.string() + " --method " + method,
        std::string("exact-") + method);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream in(r.out);
    std::string header, row;
    std::getline(in, header);
    EXPECT_EQ(header.rfind("t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags", 0), 0u)
        << header;
    int rows = 0;
    while (std::getline(in, row)) {
      ++rows;
      std::vector<std::string> f;
      std::stringstream ss(row);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      ASSERT_GE(f.size(), 15u);
      EXPECT_EQ(f[1], "T1");
      EXPECT_NEAR(std::stod(f[2]), 4.0, 1e-6) << method;
      EXPECT_NEAR(std::stod(f[3]), 3.0, 1e-6) << method;
      EXPECT_NEAR(std::stod(f[4]), 1.2, 1e-6) << method;
      EXPECT_GT(std::stod(f[5]), 0.0);  // cxx: a real covariance
      EXPECT_EQ(f[11], method);
    }
    EXPECT_EQ(rows, 2) << method;
  }
}

TEST(SolveCli, BadRecordsAreReportedWithFileAndLineSkippedAndCounted) {
  const auto anchors = write_file("anchors5b.csv", kAnchors);
  std::string text = exact_ranges();
  text += "0.2,T1,A,not-a-number\n";  // line 12: malformed
  text += "0.2,T1,Z,4.0\n";           // line 13: unknown anchor
  text += "0.2,T1,B,nan\n";           // line 14: NaN
  text += "0.05,T1,C,5.0\n";          // line 15: time going backwards
  text += "0.3,T1,D\n";               // line 16: missing field
  const auto ranges = write_file("bad_ranges.csv", text);
  const auto r =
      run_rtls("solve --anchors " + anchors.string() + " --input " + ranges.string() + " --method gn", "bad");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (int line : {12, 13, 14, 15, 16})
    EXPECT_NE(r.err.find("bad_ranges.csv:" + std::to_string(line)), std::string::npos) << line << "\n"
                                                                                       << r.err;
  EXPECT_NE(r.err.find("Z"), std::string::npos);  // names the unknown anchor
  // The two good epochs are still solved.
  EXPECT_NE(r.err.find("2 fixes from 2 epochs"), std::string::npos) << r.err;
}

TEST(SolveCli, AFileSortedByTagInsteadOfTimeLosesNothingAndSaysSo) {
  // Records stream through grouping and solving as they are read; a file not in time order across
  // tags still gives every fix, with one warning per tag that came late.
  const auto anchors = write_file("anchors5e.csv", kAnchors);
  std::string two = exact_ranges();
  std::string t2 = two.substr(two.find('\n') + 1);
  for (size_t at = t2.find(",T1,"); at != std::string::npos; at = t2.find(",T1,", at))
    t2.replace(at, 4, ",T2,");
  const auto ranges = write_file("sorted_by_tag.csv", two + t2);
  const auto r = run_rtls(
      "solve --anchors " + anchors.string() + " --input " + ranges.string() + " --method gn", "by-tag");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4 fixes from 4 epochs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("out of order"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sorted_by_tag.csv:12"), std::string::npos) << r.err;  // T2's first line
  int rows = 0;
  std::istringstream in(r.out);
  for (std::string row; std::getline(in, row);) rows += row.find(",T") != std::string::npos;
  EXPECT_EQ(rows, 4);
}

TEST(SolveCli, StrictModeStopsWithNonZeroExit) {
  const auto anchors = write_file("anchors5c.csv", kAnchors);
  const auto ranges = write_file("bad_strict.csv", exact_ranges() + "0.2,T1,A,oops\n");
  const auto r = run_rtls(
      "solve --strict --anchors " + anchors.string() + " --input " + ranges.string() + " --method gn",
      "strict");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("bad_strict.csv:12"), std::string::npos) << r.err;
}

TEST(SolveCli, MissingColumnAndUnknownMethodAreFatalWithAClearMessage) {
  const auto anchors = write_file("anchors5d.csv", kAnchors);
  const auto bad = write_file("no_range_col.csv", "t,tag,anchor\n0,T1,A\n");
  auto r = run_rtls(
      "solve --anchors " + anchors.string() + " --input " + bad.string() + " --format ranges --method gn",
      "missing");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("range"), std::string::npos) << r.err;
  // Said once: where it was reported, not again by main.
  const std::string said = "no_range_col.csv:1: missing column";
  ASSERT_NE(r.err.find(said), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(said, r.err.find(said) + 1), std::string::npos) << r.err;
  r = run_rtls("solve --anchors " + anchors.string() + " --input " + bad.string() + " --method simplex",
               "method");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("simplex"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(one of: trilateration, ls, "), std::string::npos) << "the valid choices: " << r.err;
  EXPECT_EQ(r.err.find("ekf"), std::string::npos) << "only one-shot solvers: " << r.err;
  // An unrecognised header lists what is known.
  const auto odd = write_file("odd_header.csv", "when,who,what\n0,T1,A\n");
  r = run_rtls("solve --anchors " + anchors.string() + " --input " + odd.string(), "odd-header");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("(known: ranges, tdoa, aoa, heights, util-tdoa, bielefeld-twr; see --format)"),
            std::string::npos)
      << r.err;
}

TEST(SolveCli, MethodDefaultsToRobustAndIgnoresCase) {
  const auto anchors = write_file("anchors5e.csv", kAnchors);
  const auto ranges = write_file("case_ranges.csv", exact_ranges());
  const auto dflt =
      run_rtls("solve --anchors " + anchors.string() + " --input " + ranges.string(), "default");
  EXPECT_EQ(dflt.exit_code, 0) << dflt.err;
  EXPECT_NE(dflt.err.find("with robust"), std::string::npos) << dflt.err;
  const auto upper = run_rtls(
      "solve --anchors " + anchors.string() + " --input " + ranges.string() + " --method GN", "upper");
  EXPECT_EQ(upper.exit_code, 0) << upper.err;
  EXPECT_NE(upper.out.find(",gn,"), std::string::npos) << upper.out;
}

TEST(SolveCli, DegenerateGeometryIsAnExplainedFailureNotAFix) {
  // All anchors on one line: no 3D fix exists.
  const auto anchors = write_file("line.csv", "id,x,y,z\nA,0,0,0\nB,3,0,0\nC,6,0,0\nD,9,0,0\n");
  const auto ranges =
      write_file("line_ranges.csv", "t,tag,anchor,range\n0,T,A,3\n0,T,B,2\n0,T,C,3.5\n0,T,D,6\n");
  const auto r = run_rtls(
      "solve --anchors " + anchors.string() + " --input " + ranges.string() + " --method gn", "degen");
  EXPECT_EQ(r.exit_code, 3) << "a run that solves nothing must not look like success";
  EXPECT_NE(r.err.find("degenerate_geometry"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nothing was solved (0 fixes from 1 epochs"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);  // header only
}

TEST(SolveCli, AMethodThatFitsNoEpochAndTooFewSolvedExitNonZero) {
  // Four exact ranges at t = 0 and t = 1, and a lone range at t = 2 that no solver can use.
  const auto anchors = write_file("box4.csv", "id,x,y,z\nA,0,0,0\nB,10,0,0\nC,0,10,0\nD,0,0,3\n");
  std::string text = "t,tag,anchor,range\n";
  const rtls::Vec3 p(2, 3, 1);
  const std::vector<rtls::Vec3> a = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 3}};
  for (int t = 0; t < 2; ++t)
    for (int i = 0; i < 4; ++i) text += fmt::format("{},T,{},{}\n", t, "ABCD"[i], (p - a[i]).norm());
  text += "2,T,A,3\n";
  const auto ranges = write_file("box4_ranges.csv", text);
  const std::string base = "solve --anchors " + anchors.string() + " --input " + ranges.string();
  // chan takes TDOAs only: every epoch fails with the reason, and the run says nothing was solved.
  const auto chan = run_rtls(base + " --method chan", "chan-ranges");
  EXPECT_EQ(chan.exit_code, 3);
  EXPECT_NE(chan.err.find("3 unsupported with chan"), std::string::npos) << chan.err;
  EXPECT_NE(chan.err.find("nothing was solved"), std::string::npos) << chan.err;
  // gn solves two of three: success by default, a failure when all must be solved.
  const auto gn = run_rtls(base + " --method gn", "gn-two-of-three");
  EXPECT_EQ(gn.exit_code, 0) << gn.err;
  const auto all = run_rtls(base + " --method gn --min-solved 1", "gn-all");
  EXPECT_EQ(all.exit_code, 3) << all.err;
  EXPECT_NE(all.err.find("66.7 % of the epochs solved, below --min-solved 100.0 %"), std::string::npos)
      << all.err;
  const auto empty = run_rtls("solve --anchors " + anchors.string() + " --input " +
                                  write_file("empty.csv", "t,tag,anchor,range\n").string() + " --method gn",
                              "empty");
  EXPECT_EQ(empty.exit_code, 3);
  EXPECT_NE(empty.err.find("no epoch was read"), std::string::npos) << empty.err;
}

TEST(EvalCli, JsonHasTheDocumentedKeysAndExactValues) {
  const auto est = write_file("est.csv", "t,x,y,z\n0,0.3,0.4,0\n1,1.3,0.4,0\n2,2.3,0.4,0\n");
  const auto truth = write_file("truth.csv", "t,x,y,z\n0,0,0,0\n2,2,0,0\n");
  const auto r = run_rtls(
      "eval --estimate " + est.string() + " --truth " + truth.string() + " --max-gap 5 --json", "eval");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"n", "rmse_2d", "rmse_3d", "mean_3d", "median_3d", "p90_3d", "p95_3d", "max_3d"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["n"], 3);
  EXPECT_NEAR(j["rmse_2d"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(j["max_3d"].get<double>(), 0.5, 1e-12);
}

TEST(RealData, BielefeldM2rOneShotSolversAgainstVicon) {
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "../shared/data not present";
  const auto lab = data / "bielefeld-twr" / "lab";
  for (const char* method : {"trilateration", "ls", "wls", "gn", "lm", "robust"}) {
    const auto fixes = scratch_dir(std::string("m2r-") + method) / "fixes.csv";
    auto r = run_rtls("solve --anchors " + (lab / "anchors_vicon_fit.csv").string() + " --input " +
                          (lab / "m2r.ranges.csv").string() + " --format bielefeld-twr --method " + method +
                          " --dims 2 --height 0.57 --out " + fixes.string(),
                      std::string("m2r-solve-") + method);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("690 fixes from 690 epochs"), std::string::npos) << r.err;
    r = run_rtls("eval --estimate " + fixes.string() + " --truth " + (lab / "m2r.vicon.csv").string() +
                     " --dims 2 --json",
                 std::string("m2r-eval-") + method);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const double rmse = j["rmse_2d"].get<double>();
    std::printf("[ m2r      ] %-14s n=%d rmse_2d=%.4f m p95=%.4f m\n", method, j["n"].get<int>(), rmse,
                j["p95_3d"].get<double>());
    EXPECT_GT(j["n"].get<int>(), 600);
    // The author's own time-matched figures are 0.140–0.211 m (README); a one-shot fix must be in that range.
    EXPECT_LT(rmse, 0.20) << method;
    EXPECT_GT(rmse, 0.03) << method;  // below the anchor-fit misfit would mean the test is not scoring
  }
}

TEST(RealData, UtilTdoaFlightRobustFixesFollowTheVicon) {
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "../shared/data not present";
  const auto util = data / "util-tdoa";
  const auto fixes = scratch_dir("util13") / "fixes.csv";
  auto r = run_rtls("solve --anchors " + (util / "anchors.csv").string() + " --input " +
                        (util / "0425-traj13.tdoa.csv").string() +
                        " --format util-tdoa --method robust --loss tukey" + " --out " + fixes.string(),
                    "util-solve");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_rtls(
      "eval --estimate " + fixes.string() + " --truth " + (util / "0425-traj13.gt.csv").string() + " --json",
      "util-eval");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::printf("[ util13   ] robust n=%d median_3d=%.4f m p90=%.4f m\n", j["n"].get<int>(),
              j["median_3d"].get<double>(), j["p90_3d"].get<double>());
  EXPECT_GT(j["n"].get<int>(), 700);
  EXPECT_LT(j["median_3d"].get<double>(), 0.6);  // one-shot, 50 ms windows of heavy-tailed TDoA3
}

}  // namespace
}  // namespace rtls::test
