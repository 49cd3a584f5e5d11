#include "rtls/track/gating.hpp"

#include <gtest/gtest.h>

#include "rtls/models/robust_loss.hpp"

namespace rtls::track {
namespace {

TEST(Gating, ChiSquareQuantilesMatchTables) {
  EXPECT_NEAR(chi2_quantile(1, normal_two_sided(3.0)), 9.0, 1e-9);
  EXPECT_NEAR(chi2_quantile(2, 0.95), 5.991464547, 1e-8);
  EXPECT_NEAR(chi2_quantile(3, 0.95), 7.814727903, 1e-8);
  EXPECT_NEAR(chi2_quantile(3, 0.99), 11.34486673, 1e-7);
}

TEST(Gating, ClosedGateRejectsThenOpensAfterSustainedRejectionAndClosesAgain) {
  const GateOptions o;  // 3.5 σ, good < 2 σ, 0.5 s, open below 10 %, close above 90 %
  GateState g = initial_gate(o);
  EXPECT_TRUE(gate_row(g, o, 1.0, 0.1));
  EXPECT_FALSE(gate_row(g, o, 6.0, 0.1)) << "a lone outlier is rejected";
  EXPECT_FALSE(g.open);
  // Keep rejecting: after 0.45 s of net bad rows the integrator is below 10 % and the gate opens.
  int steps = 0;
  while (!g.open && steps < 100) {
    gate_row(g, o, 6.0, 0.05);
    ++steps;
  }
  EXPECT_TRUE(g.open);
  EXPECT_GE(steps, 7);
  EXPECT_LE(steps, 9);
  EXPECT_TRUE(gate_row(g, o, 6.0, 0.05)) << "open: everything is accepted";
  steps = 0;
  while (g.open && steps < 100) {
    gate_row(g, o, 0.5, 0.05);
    ++steps;
  }
  EXPECT_FALSE(g.open);
  EXPECT_GE(steps, 8);
  EXPECT_LE(steps, 10);
  GateOptions off;
  off.enabled = false;
  EXPECT_TRUE(gate_row(g, off, 100.0, 0.1));
}

TEST(RobustWeight, HuberAndTukeyWeights) {
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kHuber, 1.5, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kHuber, -4.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kTukey, 0.0, 4.0), 1.0);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kTukey, 2.0, 4.0), 0.5625);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kTukey, 4.5, 4.0), 0.0);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kNone, 50.0, 4.0), 1.0);
}

}  // namespace
}  // namespace rtls::track
