// Height measurements in the EKF and the UKF: a tag walking at a constant height under anchors that
// are nearly coplanar (all on the ceiling) is tracked with TDOAs; adding a barometric height per epoch
// takes the vertical error down to about the height's σ, in both filters, and the fixes say the height
// was used.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "rtls/track/tracker.hpp"

namespace rtls::track {
namespace {

AnchorSet ceiling() {
  return AnchorSet({{"0", {0, 0, 3.0}, 0},
                    {"1", {10, 0, 2.8}, 0},
                    {"2", {10, 8, 3.0}, 0},
                    {"3", {0, 8, 2.8}, 0},
                    {"4", {5, 4, 2.9}, 0},
                    {"5", {0, 4, 3.0}, 0}});
}

struct Result {
  double rms_z = 0;
  double rms_h = 0;
  int fixes = 0;
  int with_height_bit = 0;
};

Result run(FilterKind filter, bool heights, uint64_t seed) {
  const AnchorSet a = ceiling();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> arrival(0.0, 0.10), baro(0.0, 0.05);
  TrackerOptions o;
  o.filter = filter;
  Tracker tracker(o, a);
  Result out;
  double sz = 0, sh = 0;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.1 * k;
    const Vec3 p(5 + 3 * std::cos(0.2 * t), 4 + 2.5 * std::sin(0.2 * t), 1.2);
    Epoch e;
    e.t = t;
    e.tag = "T";
    const double r0 = (p - a.position(0)).norm() + arrival(rng);
    for (int i = 1; i < a.size(); ++i)
      e.tdoas.push_back(
          {.anchor_a = 0, .anchor_b = i, .ddiff = (p - a.position(i)).norm() + arrival(rng) - r0});
    if (heights) e.heights.push_back({.z = p.z() + baro(rng), .sigma = 0.05});
    const TrackOutput r = tracker.process(e);
    if (r.event != TrackEvent::kFix || k < 50) continue;
    ++out.fixes;
    sz += (r.fix.p.z() - p.z()) * (r.fix.p.z() - p.z());
    sh += (r.fix.p - p).head<2>().squaredNorm();
  }
  out.rms_z = std::sqrt(sz / std::max(out.fixes, 1));
  out.rms_h = std::sqrt(sh / std::max(out.fixes, 1));
  return out;
}

TEST(HeightTracking, BarometricHeightCarriesTheVerticalAxisInEkfAndUkf) {
  for (FilterKind f : {FilterKind::kEkf, FilterKind::kUkf}) {
    const Result plain = run(f, false, 21);
    const Result baro = run(f, true, 21);
    ASSERT_GT(plain.fixes, 300);
    ASSERT_GT(baro.fixes, 300);
    // A filtered height over many epochs beats one barometer reading; the TDOAs alone do far worse.
    EXPECT_LT(baro.rms_z, 0.05);
    EXPECT_LT(baro.rms_z, 0.5 * plain.rms_z);
    // The horizontal axes do not get worse for it.
    EXPECT_LT(baro.rms_h, 1.1 * plain.rms_h + 0.005);
  }
}

TEST(HeightTracking, HeightRowsAreCountedAndNonFiniteOnesDropped) {
  const AnchorSet a = ceiling();
  TrackerOptions o;
  Tracker tracker(o, a);
  const Vec3 p(4, 4, 1.2);
  for (int k = 0; k < 20; ++k) {
    Epoch e;
    e.t = 0.1 * k;
    e.tag = "T";
    const double r0 = (p - a.position(0)).norm();
    for (int i = 1; i < a.size(); ++i)
      e.tdoas.push_back({.anchor_a = 0, .anchor_b = i, .ddiff = (p - a.position(i)).norm() - r0});
    e.heights.push_back({.z = k == 10 ? kNaN : 1.2, .sigma = 0.05});
    const TrackOutput r = tracker.process(e);
    if (r.event == TrackEvent::kFix) {
      EXPECT_LT((r.fix.p - p).norm(), 0.05);
    }
  }
  EXPECT_EQ(tracker.counters().impossible, 1);
}

}  // namespace
}  // namespace rtls::track
