// Measurement-set builders, and the bound of an actual epoch: the measured values never matter.
#include "rtls/quality/measurement_set.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/quality/crlb.hpp"

namespace rtls::quality {
namespace {

AnchorSet four() {
  return AnchorSet(
      {{"A1", {0, 0, 2.85}, 0}, {"A2", {0, 4, 0.5}, 0}, {"A3", {4, 4, 0.5}, 0}, {"A4", {4, 0, 0.5}, 0}});
}

TEST(MeasurementSet, BuildersListEveryAnchorWithTheirSigma) {
  const AnchorSet anchors = four();
  const MeasurementSet toa = toa_set(anchors, 0.07);
  ASSERT_EQ(toa.ranges.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(toa.ranges[i].anchor, i);
    EXPECT_EQ(toa.ranges[i].sigma, 0.07);
  }
  const MeasurementSet aoa = aoa_set(anchors, 0.02);
  ASSERT_EQ(aoa.aoas.size(), 4u);
  EXPECT_EQ(aoa.aoas[3].sensor, 3);
  EXPECT_EQ(aoa.aoas[3].sigma, 0.02);
  EXPECT_EQ(aoa.view().rows(), 8);
}

TEST(MeasurementSet, CommonReferenceDifferencesCarrySqrt2TimesTheArrivalSigma) {
  const AnchorSet anchors = four();
  const MeasurementSet set = tdoa_set_common_reference(anchors, 2, 0.05);
  ASSERT_EQ(set.tdoas.size(), 3u);
  const int others[] = {0, 1, 3};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(set.tdoas[k].anchor_a, 2);  // the reference is A of every pair
    EXPECT_EQ(set.tdoas[k].anchor_b, others[k]);
    EXPECT_NEAR(set.tdoas[k].sigma, 0.05 * std::sqrt(2.0), 1e-15);
  }
  EXPECT_EQ(tdoa_set_all_pairs(anchors, 0.05).tdoas.size(), 6u);
}

TEST(MeasurementSet, AppendBuildsAHybridSet) {
  const AnchorSet anchors = four();
  MeasurementSet set = toa_set(anchors, 0.1);
  set.append(tdoa_set_common_reference(anchors, 0, 0.1)).append(aoa_set(anchors, 0.01));
  EXPECT_EQ(set.count(), 4 + 3 + 4);
  EXPECT_EQ(set.view().rows(), 4 + 3 + 8);
}

TEST(MeasurementSet, BoundOfAnEpochIgnoresTheMeasuredValues) {
  const AnchorSet anchors = four();
  const Vec3 p(1.5, 1.4, 0.8);
  const MeasurementSet set = [&] {
    MeasurementSet s = toa_set(anchors, 0.1);
    s.append(tdoa_set_common_reference(anchors, 0, 0.02)).append(aoa_set(anchors, deg2rad(2.0)));
    return s;
  }();
  Epoch epoch;
  epoch.ranges = set.ranges;
  epoch.tdoas = set.tdoas;
  epoch.aoas = set.aoas;
  for (auto& r : epoch.ranges) r.range = 3.7;
  for (auto& d : epoch.tdoas) d.ddiff = -1.2;
  for (auto& a : epoch.aoas) {
    a.azimuth = 2.0;
    a.elevation = 2.5;
  }
  const Crlb a = crlb(anchors, set.view(), p, NoiseModel{});
  const Crlb b = crlb(anchors, epoch.view(), p, NoiseModel{});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.cov, b.cov);
  EXPECT_EQ(a.rows, 4 + 3 + 8);
}

TEST(MeasurementSet, WeightsAndDefaultsAreThoseOfTheSolvers) {
  const AnchorSet anchors = four();
  const Vec3 p(2.6, 2.8, 1.2);
  MeasurementSet weighted = toa_set(anchors, 0.2);
  for (auto& r : weighted.ranges) r.weight = 4.0;  // σ_eff = 0.2 / 2
  const Crlb w = crlb(anchors, weighted.view(), p, NoiseModel{});
  const Crlb plain = crlb(anchors, toa_set(anchors, 0.1).view(), p, NoiseModel{});
  EXPECT_NEAR(w.rms, plain.rms, 1e-14);
  const Crlb by_default = crlb(anchors, toa_set(anchors, 0.0).view(), p, NoiseModel{});  // 0.10 m default
  EXPECT_NEAR(by_default.rms, plain.rms, 1e-14);
}

}  // namespace
}  // namespace rtls::quality
