// rtls simulate end to end: lists, writes the native files, is byte-for-byte deterministic, and its
// output goes through rtls solve like recorded data; bad scenarios fail naming the key.
#include <gtest/gtest.h>

#include <fstream>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

TEST(SimulateCli, ListsTheBuiltInScenarios) {
  const auto r = run_rtls("simulate --list", "sim-list");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* name : {"fire-rescue ", "fire-rescue-env5", "bielefeld-lab", "sports-hall-20x20",
                           "sports-hall-20x40", "lecture-hall-aoa"})
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
}

TEST(SimulateCli, WritesNativeFilesDeterministicallyAndSolves) {
  const auto a = scratch_dir("sim-a"), b = scratch_dir("sim-b"), c = scratch_dir("sim-c");
  ASSERT_EQ(run_rtls("simulate --scenario fire-rescue --seed 5 --out " + a.string(), "sim-1").exit_code, 0);
  ASSERT_EQ(run_rtls("simulate --scenario fire-rescue --seed 5 --out " + b.string(), "sim-2").exit_code, 0);
  ASSERT_EQ(run_rtls("simulate --scenario fire-rescue --seed 6 --out " + c.string(), "sim-3").exit_code, 0);
  for (const char* f :
       {"anchors.csv", "anchors_true.csv", "tdoa.csv", "diagnostics.csv", "truth.csv", "scenario.yaml"}) {
    ASSERT_TRUE(std::filesystem::exists(a / f)) << f;
    EXPECT_EQ(slurp(a / f), slurp(b / f)) << f;
  }
  EXPECT_NE(slurp(a / "tdoa.csv"), slurp(c / "tdoa.csv"));
  EXPECT_EQ(slurp(a / "tdoa.csv").rfind("t,tag,idA,idB,ddiff,sigma\n", 0), 0u);
  EXPECT_EQ(slurp(a / "truth.csv").rfind("t,tag,x,y,z\n", 0), 0u);
  EXPECT_EQ(slurp(a / "diagnostics.csv").rfind("t,tag,anchor,fp_power,rx_power,", 0), 0u);
  // fire-rescue writes the auto-positioning errors of the paper's Table 3 into anchors.csv; the true
  // anchors are the scenario's (anchor 1 at the origin's 2.85 m mast).
  EXPECT_NE(slurp(a / "anchors.csv"), slurp(a / "anchors_true.csv"));
  EXPECT_NE(slurp(a / "anchors_true.csv").find("\n1,0,0,2.85"), std::string::npos)
      << slurp(a / "anchors_true.csv");

  const auto fixes = a / "fixes.csv";
  const auto s = run_rtls("solve --anchors " + (a / "anchors.csv").string() + " --input " +
                              (a / "tdoa.csv").string() + " --method chan --out " + fixes.string(),
                          "sim-solve");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const auto e =
      run_rtls("eval --estimate " + fixes.string() + " --truth " + (a / "truth.csv").string(), "sim-eval");
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("matched in 3D"), std::string::npos) << e.out;
}

TEST(SimulateCli, TwrAndAoaSchemesWriteTheirFiles) {
  const auto d = scratch_dir("sim-twr");
  ASSERT_EQ(
      run_rtls("simulate --scenario sports-hall-20x40 --duration 3 --out " + d.string(), "sim-twr").exit_code,
      0);
  EXPECT_EQ(slurp(d / "ranges.csv").rfind("t,tag,anchor,range,sigma\n", 0), 0u);
  const auto q = scratch_dir("sim-aoa");
  ASSERT_EQ(
      run_rtls("simulate --scenario lecture-hall-aoa --duration 2 --out " + q.string(), "sim-aoa").exit_code,
      0);
  EXPECT_EQ(slurp(q / "aoa.csv").rfind("t,tag,sensor,azimuth,elevation,sigma\n", 0), 0u);
  const auto s = run_rtls("solve --anchors " + (q / "anchors.csv").string() + " --input " +
                              (q / "aoa.csv").string() + " --method aoa-ls",
                          "sim-aoa-solve");
  EXPECT_EQ(s.exit_code, 0) << s.err;
}

TEST(SimulateCli, InterAnchorRangesAreWrittenWhenAsked) {
  const auto y = write_file("survey.yaml", R"(
anchors:
  - {id: a, position: [0, 0, 2]}
  - {id: b, position: [6, 0, 2]}
  - {id: c, position: [0, 5, 2]}
tags:
  - {id: t, trajectory: {kind: static, points: [[2, 2, 1]]}}
scheme: {kind: twr, inter_anchor_rounds: 3}
duration: 1
)");
  const auto d = scratch_dir("sim-survey");
  ASSERT_EQ(run_rtls("simulate --scenario " + y.string() + " --out " + d.string(), "sim-survey").exit_code,
            0);
  const std::string text = slurp(d / "inter_anchor.csv");
  EXPECT_EQ(text.rfind("t,idA,idB,range,sigma\n", 0), 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 3 * 3);
}

TEST(SimulateCli, BadScenarioNamesTheKey) {
  const auto y = write_file("bad.yaml", R"(
anchors:
  - {id: a, position: [0, 0, 2]}
  - {id: b, position: [6, 0, 2]}
  - {id: c, position: [0, 5, 2], clock: {drift_ppm: lots}}
tags:
  - {id: t, trajectory: {kind: static, points: [[2, 2, 1]]}}
scheme: {kind: twr}
)");
  const auto r =
      run_rtls("simulate --scenario " + y.string() + " --out " + scratch_dir("sim-bad").string(), "sim-bad");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.yaml: anchors[2].clock.drift_ppm: expected a number"), std::string::npos)
      << r.err;
  const auto u =
      run_rtls("simulate --scenario atlantis --out " + scratch_dir("sim-unknown").string(), "sim-unknown");
  EXPECT_EQ(u.exit_code, 1);
  EXPECT_NE(u.err.find("unknown scenario 'atlantis'"), std::string::npos) << u.err;
}

}  // namespace
}  // namespace rtls::test
