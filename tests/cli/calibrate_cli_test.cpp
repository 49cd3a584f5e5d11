#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

// run_rtls with a scripted stdin (the guided procedure reads the operator's answers from it).
RunResult run_with_stdin(const std::string& args, const std::string& input, const std::string& name) {
  const auto dir = scratch_dir("cli-" + name);
  const auto in = dir / "stdin", out = dir / "stdout", err = dir / "stderr";
  std::ofstream(in) << input;
  const std::string cmd = (binary_dir() / "bin" / "rtls").string() + " " + args + " <" + in.string() + " >" +
                          out.string() + " 2>" + err.string();
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string eight_anchor_survey(bool nlos) {
  const double a[8][3] = {{0, 0, 0.2},    {7, 0.3, 2.9},   {6.6, 8, 0.3},   {-0.2, 7.7, 3.1},
                          {3.4, -0.1, 3}, {7.1, 4.1, 0.2}, {3.6, 8.1, 2.8}, {0.1, 3.9, 0.25}};
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, 0.05);
  std::string csv = "idA,idB,range,sigma\n";
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      if ((i == 0 && j == 2) || (i == 1 && j == 3)) continue;
      double d = std::sqrt(std::pow(a[i][0] - a[j][0], 2) + std::pow(a[i][1] - a[j][1], 2) +
                           std::pow(a[i][2] - a[j][2], 2)) +
                 g(rng);
      if (nlos && i == 0 && j == 5) d += 0.5;
      csv += std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(d) + ",0.05\n";
    }
  return csv;
}

TEST(CalibrateCli, InterAnchorJsonAndAnchorsFile) {
  const auto ranges = write_file("cal_ranges.csv", eight_anchor_survey(true));
  const auto out = scratch_dir("cli-cal-out") / "anchors.csv";
  std::string fix;
  const double z[8] = {0.2, 2.9, 0.3, 3.1, 3, 0.2, 2.8, 0.25};
  for (int i = 0; i < 8; ++i) fix += " --fix " + std::to_string(i) + "=,," + std::to_string(z[i]);
  const RunResult r = run_rtls(
      "calibrate --inter-anchor " + ranges.string() + fix + " --one-sided --json --out " + out.string(),
      "cal-json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["anchors"].size(), 8u);
  for (const auto& a : j["anchors"])
    for (const char* k : {"id", "x", "y", "z", "sx", "sy", "sz"}) EXPECT_TRUE(a.contains(k)) << k;
  EXPECT_LT(j["rms_residual"].get<double>(), 0.1);
  ASSERT_EQ(j["flagged"].size(), 1u);
  EXPECT_EQ(j["flagged"][0]["idA"], "0");
  EXPECT_EQ(j["flagged"][0]["idB"], "5");
  EXPECT_NEAR(j["flagged"][0]["residual"].get<double>(), 0.5, 0.2);
  const std::string file = slurp(out);
  EXPECT_EQ(file.rfind("id,x,y,z,delay\n", 0), 0u) << file;
  // Text output names the flagged range.
  const RunResult t =
      run_rtls("calibrate --inter-anchor " + ranges.string() + fix + " --one-sided", "cal-text");
  EXPECT_NE(t.out.find("flagged: 0-5"), std::string::npos) << t.out;
}

// The case, through the CLI with its defaults: 8 anchors, every pair 5 times at σ = 5 cm, one pair
// missing, two blocked (+0.5 m) on the same anchor. Then anchor 7 with three partners only: the output says
// ambiguous, names the anchor and prints both places.
TEST(CalibrateCli, InterAnchorFindsBlockedPairsAndSaysWhenAmbiguous) {
  const double a[8][3] = {{0, 0, 0.2},    {7, 0.3, 2.9},   {6.6, 8, 0.3},   {-0.2, 7.7, 3.1},
                          {3.4, -0.1, 3}, {7.1, 4.1, 0.2}, {3.6, 8.1, 2.8}, {0.1, 3.9, 0.25}};
  auto dist = [&](int i, int j) {
    return std::sqrt(std::pow(a[i][0] - a[j][0], 2) + std::pow(a[i][1] - a[j][1], 2) +
                     std::pow(a[i][2] - a[j][2], 2));
  };
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 0.05);
  std::string blocked = "idA,idB,range,sigma\n";
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j) {
      if (i == 2 && j == 6) continue;
      for (int k = 0; k < 5; ++k)
        blocked +=
            std::to_string(i) + "," + std::to_string(j) + "," +
            std::to_string(dist(i, j) + g(rng) + ((i == 0 && j == 5) || (j == 5 && i == 3) ? 0.5 : 0.0)) +
            ",0.05\n";
    }
  const RunResult r =
      run_rtls("calibrate --inter-anchor " + write_file("cal_blocked.csv", blocked).string() + " --json",
               "cal-blocked");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto out = nlohmann::json::parse(r.out);
  std::set<std::string> pairs;
  for (const auto& f : out["flagged"])
    pairs.insert(f["idA"].get<std::string>() + "-" + f["idB"].get<std::string>());
  EXPECT_EQ(pairs, (std::set<std::string>{"0-5", "3-5"}));
  EXPECT_EQ(out["flagged"].size(), 10u);  // all five ranges of each
  EXPECT_GT(out["starts"].get<int>(), 1);
  // The anchors where a fit knowing the blocked pairs puts them: compare the shape through the distances.
  auto at = [&](const std::string& id) {
    for (const auto& x : out["anchors"])
      if (x["id"] == id) return std::array<double, 3>{x["x"], x["y"], x["z"]};
    return std::array<double, 3>{NAN, NAN, NAN};
  };
  for (int p = 0; p < 8; ++p)
    for (int q = p + 1; q < 8; ++q) {
      const auto u = at(std::to_string(p)), v = at(std::to_string(q));
      EXPECT_NEAR(std::hypot(u[0] - v[0], u[1] - v[1], u[2] - v[2]), dist(p, q), 0.08) << p << "-" << q;
    }
  // The flexible framework.
  std::string flexible = "idA,idB,range,sigma\n";
  for (int i = 0; i < 8; ++i)
    for (int j = i + 1; j < 8; ++j)
      if (j != 7 || i == 1 || i == 4 || i == 5)
        flexible +=
            std::to_string(i) + "," + std::to_string(j) + "," + std::to_string(dist(i, j)) + ",0.02\n";
  const auto file = write_file("cal_flexible.csv", flexible);
  const RunResult f = run_rtls("calibrate --inter-anchor " + file.string() + " --json", "cal-flex");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto fj = nlohmann::json::parse(f.out);
  EXPECT_TRUE(fj["ambiguous"].get<bool>());
  ASSERT_EQ(fj["alternatives"].size(), 1u);
  EXPECT_EQ(fj["alternatives"][0]["moved"], nlohmann::json::array({"7"}));
  const RunResult t = run_rtls("calibrate --inter-anchor " + file.string(), "cal-flex-text");
  EXPECT_NE(t.out.find("AMBIGUOUS"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("  or        7"), std::string::npos) << t.out;
  // --no-search: the single fit, which cannot say so.
  const RunResult n =
      run_rtls("calibrate --inter-anchor " + file.string() + " --json --no-search", "cal-flex-one");
  ASSERT_EQ(n.exit_code, 0) << n.err;
  EXPECT_FALSE(nlohmann::json::parse(n.out)["ambiguous"].get<bool>());
}

TEST(CalibrateCli, InterAnchorBadInput) {
  const auto bad = write_file("cal_bad.csv", "idA,idB,range\nA,B,5\nA,C,-3\nB,C,4\nA,D,4\n");
  const RunResult r = run_rtls("calibrate --inter-anchor " + bad.string(), "cal-bad");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cal_bad.csv:3: invalid value: negative range -3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("has ranges to only"), std::string::npos) << r.err;
}

TEST(CalibrateCli, GuidedFireRescueFromScriptedStdin) {
  const auto out = scratch_dir("cli-fr") / "anchors.csv";
  // The operator types h, h0, a negative d12 (re-asked), then d12, d14 and the diagonal.
  const RunResult r = run_with_stdin("calibrate --procedure fire-rescue --out " + out.string(),
                                     "2.85\n0.5\n-4.6\n4.6391\n4.6391\n5.6569\n", "fr-stdin");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("Step 2."), std::string::npos);
  EXPECT_NE(r.out.find("d12 = -4.6 m is negative"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("anchor 3: (4.000, 4.000, 0.500)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("angle 2-origin-4 from d24: 90.0"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(out).rfind("id,x,y,z,delay\n1,0,0,2.85,0\n", 0), 0u) << slurp(out);
}

TEST(CalibrateCli, FireRescueFromFileRejectsImpossibleDistances) {
  const auto out = scratch_dir("cli-fr-bad") / "anchors.csv";
  const auto tri = write_file("fr_tri.csv", "idA,idB,range\n1,2,4.6391\n4,1,4.6391\n2,4,9.5\n");
  const RunResult r = run_rtls("calibrate --procedure fire-rescue --h 2.85 --h0 0.5 --distances " +
                                   tri.string() + " --out " + out.string(),
                               "fr-tri");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("violates the triangle inequality"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  const auto shortd = write_file("fr_short.csv", "idA,idB,range\n1,2,2.0\n1,4,4.6\n");
  const RunResult s = run_rtls("calibrate --procedure fire-rescue --h 2.85 --h0 0.5 --distances " +
                                   shortd.string() + " --out " + out.string(),
                               "fr-short");
  EXPECT_EQ(s.exit_code, 1);
  EXPECT_NE(s.err.find("d12 = 2 m is impossible"), std::string::npos) << s.err;
  const RunResult e =
      run_with_stdin("calibrate --procedure fire-rescue --out " + out.string(), "2.85\n", "fr-eof");
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("input ended before h0"), std::string::npos) << e.err;
}

TEST(CalibrateCli, RefineOnUtil) {
  const auto dir = shared_data() / "util-tdoa";
  if (!std::filesystem::exists(dir / "0425-traj13.tdoa.csv")) GTEST_SKIP() << "no UTIL data";
  const RunResult r = run_rtls("calibrate --refine --anchors " + (dir / "anchors.csv").string() +
                                   " --input " + (dir / "0425-traj13.tdoa.csv").string() +
                                   " --format util-tdoa --min-height 0.5 --sigma 0.15 --json",
                               "cal-refine");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["anchors"].size(), 8u);
  EXPECT_LT(j["rms_residual"].get<double>(), j["rms_residual_before"].get<double>());
  EXPECT_GT(j["epochs"].get<int>(), 300);
}

TEST(CalibrateCli, RefineTwoFlightsHoldsUnmeasuredModes) {
  const auto dir = shared_data() / "util-tdoa";
  if (!std::filesystem::exists(dir / "0425-traj17.tdoa.csv")) GTEST_SKIP() << "no UTIL data";
  const RunResult r = run_rtls("calibrate --refine --anchors " + (dir / "anchors.csv").string() +
                                   " --input " + (dir / "0425-traj15.tdoa.csv").string() + " --input " +
                                   (dir / "0425-traj17.tdoa.csv").string() +
                                   " --format util-tdoa --min-height 0.5 --sigma 0.15 --systematic 0.05"
                                   " --stride 4 --json",
                               "cal-refine-two");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["flights"].get<int>(), 2);
  EXPECT_EQ(j["modes"].get<int>(), 24);
  EXPECT_GE(j["modes_moved"].get<int>(), 1);
  EXPECT_LE(j["modes_moved"].get<int>(), 8);
  EXPECT_EQ(j["mode_sensitivity"].size(), 24u);
  const RunResult bad = run_rtls("calibrate --refine --anchors " + (dir / "anchors.csv").string() +
                                     " --input " + (dir / "0425-traj15.tdoa.csv").string() + " --stride 0",
                                 "cal-refine-stride");
  EXPECT_NE(bad.exit_code, 0);
}

}  // namespace
}  // namespace rtls::test
