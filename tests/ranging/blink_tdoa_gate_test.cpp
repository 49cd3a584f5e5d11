// Blink → TDOA (sign convention, reference fallback) and the plausibility gate.
#include <gtest/gtest.h>

#include <array>

#include "rtls/core/anchor.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/ranging/blink_tdoa.hpp"
#include "rtls/ranging/tdoa_gate.hpp"

namespace rtls::ranging {
namespace {

AnchorSet square() {
  return AnchorSet(
      {{"A", Vec3(0, 0, 0)}, {"B", Vec3(10, 0, 0)}, {"C", Vec3(10, 10, 0)}, {"D", Vec3(0, 10, 0)}});
}

AssembledBlink blink_from(const AnchorSet& anchors, const Vec3& p, double t_emit,
                          std::initializer_list<int> ids) {
  AssembledBlink b;
  b.tag = 0;
  b.t_first = 1e300;
  for (const int i : ids) {
    b.anchors[static_cast<size_t>(b.count)] = i;
    b.times[static_cast<size_t>(b.count)] = t_emit + (p - anchors.position(i)).norm() / kSpeedOfLightVacuum;
    b.t_first = std::min(b.t_first, b.times[static_cast<size_t>(b.count)]);
    ++b.count;
  }
  return b;
}

TEST(BlinkTdoa, DifferencesFollowTheConventionAgainstTheReference) {
  const AnchorSet anchors = square();
  const Vec3 p(2, 3, 1);
  const AssembledBlink b = blink_from(anchors, p, 5.0, {2, 0, 1, 3});
  std::array<TdoaMeas, 8> out{};
  BlinkTdoaOptions o;
  o.reference = 1;
  o.sigma = 0.05;
  const BlinkTdoa r = blink_to_tdoa(b, o, out);
  EXPECT_EQ(r.reference, 1);
  EXPECT_FALSE(r.fallback);
  ASSERT_EQ(r.count, 3);
  for (int i = 0; i < r.count; ++i) {
    const TdoaMeas& m = out[static_cast<size_t>(i)];
    EXPECT_EQ(m.anchor_a, 1);
    const double expected = (p - anchors.position(m.anchor_b)).norm() - (p - anchors.position(1)).norm();
    EXPECT_NEAR(m.ddiff, expected, 1e-6);  // 5 s of emission time: double rounding ≈ 1e-15 s
    EXPECT_EQ(m.sigma, 0.05);
  }
}

TEST(BlinkTdoa, MissingReferenceFallsBackToTheEarliestArrivalOrIsRefused) {
  const AnchorSet anchors = square();
  const AssembledBlink b = blink_from(anchors, Vec3(9, 9, 0), 0.0, {0, 1, 2});  // D (3) missed it
  std::array<TdoaMeas, 8> out{};
  BlinkTdoaOptions o;
  o.reference = 3;
  const BlinkTdoa r = blink_to_tdoa(b, o, out);
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.reference, 2);  // C is nearest to (9, 9)
  EXPECT_EQ(r.count, 2);
  o.fallback_to_earliest = false;
  EXPECT_EQ(blink_to_tdoa(b, o, out).reference, -1);
}

TEST(TdoaGate, RejectsDifferencesBeyondTheBaselineAndNearItsExtension) {
  const AnchorSet anchors = square();  // |A − B| = 10 m
  TdoaGate gate;
  EXPECT_EQ(gate.check(anchors, {0, 1, 3.0}), TdoaGateResult::kPass);
  EXPECT_EQ(gate.check(anchors, {0, 1, -8.4}), TdoaGateResult::kPass);
  EXPECT_EQ(gate.check(anchors, {0, 1, 8.6}), TdoaGateResult::kPoorGeometry);       // 0.86 of the baseline
  EXPECT_EQ(gate.check(anchors, {0, 1, -10.2}), TdoaGateResult::kExceedsBaseline);  // impossible
  EXPECT_EQ(gate.check(anchors, {0, 0, 1.0}), TdoaGateResult::kInvalid);
  EXPECT_EQ(gate.check(anchors, {0, 7, 1.0}), TdoaGateResult::kInvalid);
  const TdoaGateStats& s = gate.stats();
  EXPECT_EQ(s.passed, 2u);
  EXPECT_EQ(s.poor_geometry, 1u);
  EXPECT_EQ(s.exceeds_baseline, 1u);
  EXPECT_EQ(s.invalid, 2u);
  EXPECT_EQ(s.rejected(), 4u);
  TdoaGate physical_only({0.0, false, 0.85});
  EXPECT_EQ(physical_only.check(anchors, {0, 1, 9.9}), TdoaGateResult::kPass);
  // A true difference of a tag on the far extension of the baseline is exactly |A − B|: rejected.
  EXPECT_EQ(physical_only.check(anchors, {0, 1, 10.0}), TdoaGateResult::kExceedsBaseline);
}

}  // namespace
}  // namespace rtls::ranging
