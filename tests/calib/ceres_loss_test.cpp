// The one loss family: exact weights of each loss, the names, and calibration's Ceres losses giving the
// same IRLS weight ρ'(u²) as the solvers' and trackers' w(u) for every loss and threshold.
#include "calib/ceres_loss.hpp"

#include <gtest/gtest.h>

#include <memory>

namespace rtls::calib {
namespace {

TEST(RobustLoss, ExactWeights) {
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kNone, 50.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kHuber, 1.5, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kHuber, -4.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kCauchy, 2.0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kTukey, 2.0, 4.0), 0.5625);
  EXPECT_DOUBLE_EQ(loss_weight(Loss::kTukey, -4.5, 4.0), 0.0);
  for (Loss l : {Loss::kNone, Loss::kHuber, Loss::kCauchy, Loss::kTukey}) {
    ASSERT_TRUE(loss_from_name(loss_name(l)).has_value());
    EXPECT_EQ(*loss_from_name(loss_name(l)), l);
    EXPECT_DOUBLE_EQ(loss_weight(l, 0.0, default_loss_scale(l)), 1.0);
  }
  EXPECT_FALSE(loss_from_name("l1").has_value());
}

TEST(RobustLoss, CeresLossesGiveTheSameWeights) {
  EXPECT_EQ(make_ceres_loss(Loss::kNone, 1.0), nullptr);
  for (Loss l : {Loss::kHuber, Loss::kCauchy, Loss::kTukey})
    for (double k : {1.0, 2.5, 4.6851}) {
      std::unique_ptr<ceres::LossFunction> c(make_ceres_loss(l, k));
      ASSERT_NE(c, nullptr);
      for (double u : {0.0, 0.3, 1.0, 2.0, 3.7, 8.0}) {
        double rho[3];
        c->Evaluate(u * u, rho);
        EXPECT_NEAR(rho[1], loss_weight(l, u, k), 1e-12) << loss_name(l) << " k " << k << " u " << u;
      }
    }
}

}  // namespace
}  // namespace rtls::calib
