// Antenna-delay (range-bias) calibration on the real Bielefeld TWR log 4vnm (static tag, Vicon truth):
// calibrate on the first half of the log, apply to the second half.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "rtls/core/constants.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/track_io.hpp"
#include "rtls/ranging/antenna_delay.hpp"
#include "support/test_support.hpp"

namespace rtls::ranging {
namespace {

TEST(RealDataBias, CalibratedAnchorDelaysRemoveTheStaticRangeBiasOf4vnm) {
  const auto dir = test::shared_data() / "bielefeld-twr" / "lab";
  if (!std::filesystem::exists(dir / "4vnm.ranges.csv")) GTEST_SKIP() << "shared data not available";
  io::Diagnostics diag;
  // Anchors in the Vicon frame (fitted by the data set's authors), so that Vicon gives true distances.
  const AnchorSet anchors = io::read_anchors(dir / "anchors_vicon_fit.csv", diag);
  const auto ranges = io::read_measurements(dir / "4vnm.ranges.csv", anchors, diag);
  const auto vicon = io::read_track(dir / "4vnm.vicon.csv", diag);
  ASSERT_EQ(anchors.size(), 4);
  ASSERT_GT(ranges.size(), 9000u);
  // The tag is static: its position is the mean of the Vicon track.
  Vec3 tag = Vec3::Zero();
  for (const auto& p : vicon) tag += p.p / static_cast<double>(vicon.size());

  // Device 0 is the tag (delay fixed at 0: with one tag only the pair sums are observable), devices
  // 1–4 the anchors. Gross outliers (> 0.5 m from the truth, as in the data set's own residual table)
  // are left out.
  const double t_split = ranges[ranges.size() / 2].t;
  std::vector<DelayObservation> first;
  for (const auto& r : ranges) {
    const RangeMeas* m = r.range();
    const double d = (tag - anchors.position(m->anchor)).norm();
    if (r.t < t_split && std::abs(m->range - d) < 0.5) first.push_back({0, 1 + m->anchor, m->range, d});
  }
  const std::pair<int, double> fixed[] = {{0, 0.0}};
  DelayFitOptions o;
  o.fixed = fixed;
  const AntennaDelayFit fit = calibrate_antenna_delays(first, 5, o);
  ASSERT_EQ(fit.status, DelayFitStatus::kOk);

  // The per-anchor biases match the data set's median residuals (lab/range_residuals.csv: −0.146,
  // +0.162, +0.042, −0.170 m) within 2 cm, each with a standard error below 2 mm.
  const double median[4] = {-0.1456, 0.1622, 0.0423, -0.1703};
  for (int a = 0; a < 4; ++a) {
    const double bias = fit.delay[static_cast<size_t>(1 + a)] * kSpeedOfLightVacuum;
    EXPECT_NEAR(bias, median[a], 0.02) << a;
    EXPECT_LT(fit.sigma[static_cast<size_t>(1 + a)] * kSpeedOfLightVacuum, 0.002) << a;
  }
  // Second half: the calibrated ranges are unbiased per anchor and their RMS error drops from
  // ≈ 14 cm to the noise level (≈ 2 cm).
  double raw_sq = 0, cal_sq = 0, cal_sum[4] = {0, 0, 0, 0};
  int n = 0, per[4] = {0, 0, 0, 0};
  for (const auto& r : ranges) {
    const RangeMeas* m = r.range();
    const double d = (tag - anchors.position(m->anchor)).norm();
    if (r.t < t_split || std::abs(m->range - d) >= 0.5) continue;
    const double cal = m->range - fit.delay[static_cast<size_t>(1 + m->anchor)] * kSpeedOfLightVacuum;
    raw_sq += (m->range - d) * (m->range - d);
    cal_sq += (cal - d) * (cal - d);
    cal_sum[m->anchor] += cal - d;
    ++per[m->anchor];
    ++n;
  }
  const double raw_rms = std::sqrt(raw_sq / n), cal_rms = std::sqrt(cal_sq / n);
  RecordProperty("raw_rms_m", std::to_string(raw_rms));
  RecordProperty("calibrated_rms_m", std::to_string(cal_rms));
  EXPECT_GT(raw_rms, 0.12);
  EXPECT_LT(cal_rms, 0.035);
  for (int a = 0; a < 4; ++a) EXPECT_NEAR(cal_sum[a] / per[a], 0.0, 0.01) << a;
}

}  // namespace
}  // namespace rtls::ranging
