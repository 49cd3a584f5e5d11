// rtls track end to end: real Bielefeld m2r through rtls track + rtls eval with an RMSE bound the
// filters achieve, the fix format, and bad options.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

double rmse_2d(const std::string& fixes, const std::string& truth, const std::string& name) {
  const auto r =
      run_rtls("eval --estimate " + fixes + " --truth " + truth + " --dims 2 --json", name + "-eval");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out)["rmse_2d"].get<double>();
}

TEST(TrackCli, BielefeldM2rFiltersBeatTheAuthorsBestAgainstVicon) {
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto lab = data / "bielefeld-twr" / "lab";
  const std::string common = "track --anchors " + (lab / "anchors_vicon_fit.csv").string() + " --input " +
                             (lab / "m2r.ranges.csv").string() + " --dims 2 --height 0.57";
  const auto dir = scratch_dir("track-m2r");
  for (const std::string f : {"ekf", "ukf", "kf"}) {
    const auto out = (dir / (f + ".csv")).string();
    const auto r = run_rtls(common + " --filter " + f + " --model cv --out " + out, "track-m2r-" + f);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("690 epochs"), std::string::npos) << r.err;
    const std::string text = slurp(out);
    EXPECT_NE(text.find("," + f + ","), std::string::npos) << "method column names the filter";
    EXPECT_NE(text.find("fixed_height"), std::string::npos);
    const double rmse = rmse_2d(out, (lab / "m2r.vicon.csv").string(), "track-m2r-" + f);
    // Measured 0.09x m (docs/tracking.md); the author's best of five is 0.141 m.
    EXPECT_LT(rmse, f == "kf" ? 0.125 : 0.113) << f;
  }
}

TEST(TrackCli, ALogThatNeverInitialisesExitsNonZero) {
  // All anchors on one line: the tracker can never be initialised, so no epoch becomes a fix.
  const auto anchors = write_file("track_line.csv", "id,x,y,z\nA,0,0,0\nB,3,0,0\nC,6,0,0\nD,9,0,0\n");
  std::string text = "t,tag,anchor,range\n";
  for (int k = 0; k < 5; ++k) text += fmt::format("{0},T,A,3\n{0},T,B,2\n{0},T,C,3.5\n{0},T,D,6\n", 0.1 * k);
  const auto ranges = write_file("track_line_ranges.csv", text);
  const auto r =
      run_rtls("track --anchors " + anchors.string() + " --input " + ranges.string(), "track-line");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("rtls track: error: nothing was solved (0 fixes from 5 epochs"), std::string::npos)
      << r.err;
}

TEST(TrackCli, BadOptionsAreRejectedWithAMessage) {
  const auto anchors = write_file("track_anchors.csv", "id,x,y,z\nA,0,0,0\nB,5,0,0\nC,0,5,0\nD,5,5,2\n");
  const auto input = write_file("track_ranges.csv", "t,tag,anchor,range\n0,T,A,1\n");
  auto r = run_rtls("track --anchors " + anchors.string() + " --input " + input.string() + " --filter pf",
                    "track-bad1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--filter"), std::string::npos) << r.err;
  r = run_rtls("track --anchors " + anchors.string() + " --input " + input.string() + " --dims 2",
               "track-bad2");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--height"), std::string::npos) << r.err;
  r = run_rtls(
      "track --anchors " + anchors.string() + " --input " + input.string() + " --filter kf --anchor-bias 0.1",
      "track-bad3");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--anchor-bias needs"), std::string::npos) << r.err;
}

// m2r through the EKF with extra options; out receives the fixes file, the result the run.
struct M2rRun {
  RunResult run;
  std::string fixes, truth;
};
M2rRun track_m2r(const std::filesystem::path& lab, const std::string& extra, const std::string& name) {
  M2rRun m;
  m.fixes = (scratch_dir(name) / "ekf.csv").string();
  m.truth = (lab / "m2r.vicon.csv").string();
  m.run = run_rtls("track --anchors " + (lab / "anchors_vicon_fit.csv").string() + " --input " +
                       (lab / "m2r.ranges.csv").string() + " --dims 2 --height 0.57 --filter ekf " + extra +
                       " --out " + m.fixes,
                   name);
  return m;
}

TEST(TrackCli, SmoothingTheM2rLogOffline) {
  // Measured: EKF 0.100 m filtered, 0.097 m smoothed (docs/tracking.md).
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto m = track_m2r(data / "bielefeld-twr" / "lab", "--smooth", "track-smooth");
  ASSERT_EQ(m.run.exit_code, 0) << m.run.err;
  EXPECT_NE(m.run.err.find("smoothed (RTS)"), std::string::npos) << m.run.err;
  EXPECT_NE(slurp(m.fixes).find("fixed_height|smoothed"), std::string::npos);
  EXPECT_LT(rmse_2d(m.fixes, m.truth, "track-smooth"), 0.099);
}

// Fixed lag: every fix comes out, smoothed over the next 0.5 s, at least as close as the filter's.
TEST(TrackCli, FixedLagSmoothingOfTheM2rLog) {
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto lab = data / "bielefeld-twr" / "lab";
  const auto filtered = track_m2r(lab, "", "track-lag-filter");
  const auto lagged = track_m2r(lab, "--lag 0.5", "track-lag");
  ASSERT_EQ(filtered.run.exit_code, 0) << filtered.run.err;
  ASSERT_EQ(lagged.run.exit_code, 0) << lagged.run.err;
  EXPECT_NE(lagged.run.err.find("smoothed with a 0.5 s lag"), std::string::npos) << lagged.run.err;
  auto lines = [](const std::string& text) { return std::count(text.begin(), text.end(), '\n'); };
  const std::string out = slurp(lagged.fixes);
  EXPECT_EQ(lines(out), lines(slurp(filtered.fixes)));
  EXPECT_NE(out.find("fixed_height|smoothed"), std::string::npos);
  const double ef = rmse_2d(filtered.fixes, filtered.truth, "track-lag-filter");
  const double el = rmse_2d(lagged.fixes, lagged.truth, "track-lag");
  EXPECT_LE(el, ef + 1e-3) << "filtered " << ef << " lagged " << el;
  // --lag and --smooth are two ways of smoothing: one at a time; a negative lag is refused.
  const RunResult both = track_m2r(lab, "--lag 0.5 --smooth", "track-lag-both").run;
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
  EXPECT_NE(track_m2r(lab, "--lag -1", "track-lag-negative").run.exit_code, 0);
}

TEST(TrackCli, UtilWithTheDefaultsSaysWhatItLearnedAndEvalScoresTheAntennaAndTheCovariance) {
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto u = data / "util-tdoa";
  const auto out = scratch_dir("track-util-defaults") / "fixes.csv";
  const auto r =
      run_rtls("track --anchors " + (u / "anchors.csv").string() + " --input " +
                   (u / "0425-traj2.tdoa.csv").string() + " --format util-tdoa --out " + out.string(),
               "track-util-defaults");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("learned noise, tag 0: tdoa sigma x"), std::string::npos) << r.err;
  const std::string truth = (u / "0425-traj2.gt.csv").string();
  auto eval = [&](const std::string& extra, const std::string& name) {
    return run_rtls("eval --estimate " + out.string() + " --truth " + truth + " --dims 3 " + extra, name);
  };
  const auto body = eval("--json", "track-util-eval-body");
  const auto antenna = eval("--json --lever -0.01245,0.00127,0.0908", "track-util-eval-antenna");
  ASSERT_EQ(body.exit_code, 0) << body.err;
  ASSERT_EQ(antenna.exit_code, 0) << antenna.err;
  const auto jb = nlohmann::json::parse(body.out), ja = nlohmann::json::parse(antenna.out);
  // The antenna sits 9 cm above the body origin: the mean z error shrinks, so does the median.
  EXPECT_LT(ja["median_3d"].get<double>(), jb["median_3d"].get<double>());
  EXPECT_EQ(ja["consistency"]["n"], ja["n"]);  // every fix states its covariance
  EXPECT_GT(ja["consistency"]["coverage_99"].get<double>(), 0.3);
  const auto text = eval("--lever -0.01245,0.00127,0.0908", "track-util-eval-text");
  EXPECT_NE(text.out.find("inside their 99 %"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("errors above 1 m"), std::string::npos) << text.out;
  // A lever arm needs a pose: two numbers, or a truth without quaternion columns, are refused.
  EXPECT_NE(eval("--lever 0,0", "track-util-eval-two").exit_code, 0);
  const auto plain =
      run_rtls("eval --estimate " + out.string() + " --truth " + out.string() + " --dims 3 --lever 0,0,0.09",
               "track-util-eval-plain");
  EXPECT_NE(plain.exit_code, 0);
  EXPECT_NE(plain.err.find("qx"), std::string::npos) << plain.err;
}

TEST(TrackCli, StartsAreFlaggedUntilConfirmedAndTheCheckCanBeTurnedOff) {
  // UTIL traj14 starts with the drone on the floor, level with the low anchors: the first starts are
  // mirror roots or fits at a σ far below the real one, which the next epochs contradict (measured:
  // 16 starts rejected before take-off), and their fixes say so.
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto u = data / "util-tdoa";
  const auto dir = scratch_dir("track-util-confirm");
  auto track = [&](const std::string& extra, const std::string& name) {
    return run_rtls("track --anchors " + (u / "anchors.csv").string() + " --input " +
                        (u / "0425-traj14.tdoa.csv").string() + " --format util-tdoa --out " +
                        (dir / (name + ".csv")).string() + extra,
                    name);
  };
  auto unconfirmed = [&](const std::string& name) {
    std::ifstream in(dir / (name + ".csv"));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line.find("unconfirmed") != std::string::npos;
    return n;
  };
  const auto def = track("", "confirm-default");
  ASSERT_EQ(def.exit_code, 0) << def.err;
  EXPECT_EQ(def.err.find("; 0 starts rejected"), std::string::npos) << def.err;
  EXPECT_NE(def.err.find("starts rejected by the epochs after them"), std::string::npos) << def.err;
  EXPECT_GE(unconfirmed("confirm-default"), 10);
  const auto off = track(" --confirm-epochs 0", "confirm-off");
  ASSERT_EQ(off.exit_code, 0) << off.err;
  EXPECT_NE(
      off.err.find("; 0 starts rejected by the epochs after them, 0 fixes before a start was confirmed"),
      std::string::npos)
      << off.err;
  EXPECT_EQ(unconfirmed("confirm-off"), 0);
  EXPECT_NE(track(" --confirm-epochs -1", "confirm-bad").exit_code, 0);
}

TEST(TrackCli, AnchorBiasStatesLearnTheM2rOffsets) {
  // The learned biases against the README's medians (range_residuals.csv: −0.038, +0.016, +0.044,
  // −0.013 m); measured −0.047, −0.007, +0.061, +0.012 m (docs/tracking.md).
  const auto data = shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto m = track_m2r(data / "bielefeld-twr" / "lab", "--anchor-bias 0.2", "track-bias");
  const auto& r = m.run;
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto at = r.err.find("anchor biases (m), tag 0:");
  ASSERT_NE(at, std::string::npos) << r.err;
  const double readme[4] = {-0.038, 0.016, 0.044, -0.013};
  for (int i = 0; i < 4; ++i) {
    const auto key = r.err.find(" " + std::to_string(i) + "=", at);
    ASSERT_NE(key, std::string::npos) << r.err;
    EXPECT_NEAR(std::stod(r.err.substr(key + 3)), readme[i], 0.035) << "anchor " << i;
  }
  EXPECT_LT(rmse_2d(m.fixes, m.truth, "track-bias"), 0.12);
}

}  // namespace
}  // namespace rtls::test
