// Height measurements through the real binary: `rtls simulate` writes a tag's barometer as heights.csv,
// `rtls solve` / `rtls track --heights` merge it in, and `--height H --height-sigma S` adds a known
// mounting height. Anchors almost in one plane (z 2.8 … 2.9 m) leave the tag's height poorly observed:
// that is where a height measurement must show.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "cli/cli_support.hpp"
#include "support/baro_scenario.hpp"

namespace rtls::test {
namespace {

constexpr double kTagZ = 1.1;

// A static tag at (4, 3, 1.1) ranged by four ceiling anchors, with a barometer of 0.2 m 1σ.
// Each test simulates into its own folder: ctest runs them in parallel.
std::filesystem::path simulate_baro_site(const std::string& name) {
  const auto d = scratch_dir("heights-site-" + name);
  std::ofstream(d / "baro.yaml") << baro_scenario(20, 7, "    barometer: {sigma: 0.2}");
  const auto r =
      run_rtls("simulate --quiet --scenario " + (d / "baro.yaml").string() + " --out " + (d / "out").string(),
               "heights-sim-" + name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("201 heights"), std::string::npos) << r.err;
  return d / "out";
}

struct ZErrors {
  int fixes = 0;
  int n_meas = 0;        // summed over the fixes
  double rmse = NAN;     // of z − 1.1
  double mean_sz = NAN;  // mean of √czz
  double mean_dz = NAN;  // mean of z − 1.1
};

// z errors of the fixes `rtls solve`/`track` print (docs/formats.md: z, czz and n_meas are columns 5, 11,
// 13).
ZErrors z_errors(const std::string& fixes_csv) {
  std::istringstream in(fixes_csv);
  std::string row;
  std::getline(in, row);  // header
  ZErrors e;
  double sum = 0.0, sz = 0.0, dzs = 0.0;
  while (std::getline(in, row)) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() < 13) continue;
    const double dz = std::stod(f[4]) - kTagZ;
    sum += dz * dz;
    dzs += dz;
    sz += std::sqrt(std::stod(f[10]));
    e.n_meas += std::stoi(f[12]);
    ++e.fixes;
  }
  if (e.fixes > 0) e.rmse = std::sqrt(sum / e.fixes);
  if (e.fixes > 0) e.mean_sz = sz / e.fixes;
  if (e.fixes > 0) e.mean_dz = dzs / e.fixes;
  return e;
}

TEST(HeightsCli, SimulatedBarometerIsWrittenAndReadBack) {
  const auto out = simulate_baro_site("written");
  const std::string text = slurp(out / "heights.csv");
  ASSERT_EQ(text.rfind("t,tag,z,sigma\n", 0), 0u) << text.substr(0, 80);
  // One height per epoch, each within 5σ of the truth.
  std::istringstream in(text);
  std::string row;
  std::getline(in, row);
  int n = 0;
  while (std::getline(in, row)) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 4u) << row;
    EXPECT_EQ(f[1], "T");
    EXPECT_NEAR(std::stod(f[2]), kTagZ, 1.0) << row;
    ++n;
  }
  EXPECT_EQ(n, 201);  // t = 0, 0.1, …, 20
}

TEST(HeightsCli, BarometerHeightsSharpenTheVerticalOfSolveAndTrack) {
  const auto out = simulate_baro_site("sharpen");
  const std::string base =
      "--anchors " + (out / "anchors.csv").string() + " --input " + (out / "ranges.csv").string();
  const std::string heights = " --heights " + (out / "heights.csv").string();
  for (const std::string cmd : {"solve --method gn ", "track --filter ekf "}) {
    const auto without = run_rtls(cmd + base, "heights-without");
    const auto with = run_rtls(cmd + base + heights, "heights-with");
    ASSERT_EQ(without.exit_code, 0) << without.err;
    ASSERT_EQ(with.exit_code, 0) << with.err;
    const ZErrors a = z_errors(without.out), b = z_errors(with.out);
    EXPECT_GE(b.fixes, 190) << cmd << with.err;
    EXPECT_EQ(b.fixes, a.fixes) << cmd;
    EXPECT_EQ(b.n_meas, a.n_meas + b.fixes) << cmd << ": one height row more in every fix";
    EXPECT_LT(b.rmse, a.rmse) << cmd << " without " << a.rmse << " with " << b.rmse;
    if (cmd.starts_with("solve")) {
      // One-shot: the ranges alone leave z to within a metre; each fix has one 0.2 m height.
      EXPECT_GT(a.rmse, 0.5);
      EXPECT_LT(b.rmse, 0.25);
      EXPECT_LT(b.rmse, 0.3 * a.rmse);
      EXPECT_LT(b.mean_sz, 0.21);  // and the covariance says so
    }
  }
}

TEST(HeightsCli, KnownMountingHeightWithItsSigma) {
  const auto out = simulate_baro_site("mount");
  const std::string base = "solve --method gn --anchors " + (out / "anchors.csv").string() + " --input " +
                           (out / "ranges.csv").string();
  const auto r = run_rtls(base + " --height 1.1 --height-sigma 0.02", "heights-mount");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ZErrors e = z_errors(r.out);
  EXPECT_EQ(e.fixes, 201);
  EXPECT_LT(e.rmse, 0.03);
  // A mounting height 0.4 m off pulls z by the share of its information: with the ranges' own σz (from
  // their covariance) the Gaussian posterior moves by 0.4 · σz² / (σz² + 0.02²).
  const ZErrors ranges = z_errors(run_rtls(base, "heights-ranges").out);
  const ZErrors off = z_errors(run_rtls(base + " --height 1.5 --height-sigma 0.02", "heights-off").out);
  const double sz2 = ranges.mean_sz * ranges.mean_sz;
  EXPECT_NEAR(off.mean_dz, 0.4 * sz2 / (sz2 + 0.02 * 0.02), 0.03) << "ranges-only σz " << ranges.mean_sz;
  EXPECT_LT(off.mean_sz, 0.02);

  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {" --height-sigma 0.1", "--height-sigma needs --height"},
           {" --height 1.1 --height-sigma -1", "--height-sigma must be a positive number"},
           {" --dims 2 --height 1.1 --height-sigma 0.1", "--height-sigma is for --dims 3"}}) {
    const auto bad = run_rtls(base + args, "heights-bad");
    EXPECT_NE(bad.exit_code, 0) << args;
    EXPECT_NE(bad.err.find(message), std::string::npos) << args << ": " << bad.err;
  }
}

TEST(HeightsCli, BadHeightRowsAreReportedWithTheirFileAndTheRestIsUsed) {
  const auto out = simulate_baro_site("badrows");
  const auto bad = write_file("heights_bad.csv", "t,tag,z\n0,T,1.1\n0.1,T,abc\n0.2,T,nan\n0.3,T,1.1\n");
  const auto r = run_rtls("solve --method gn --anchors " + (out / "anchors.csv").string() + " --input " +
                              (out / "ranges.csv").string() + " --heights " + bad.string(),
                          "heights-badrows");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("heights_bad.csv:3:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("heights_bad.csv:4:"), std::string::npos) << r.err;
  EXPECT_EQ(z_errors(r.out).fixes, 201);
}

}  // namespace
}  // namespace rtls::test
