// Cross-checks of eval against figures stated in the dataset READMEs.
#include <gtest/gtest.h>

#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/eval/align.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/track_io.hpp"
#include "support/test_support.hpp"

namespace rtls::eval {
namespace {

// bielefeld-twr/README.md: the author's 2-D estimates against the Vicon track mapped into the anchor
// frame with vicon_to_anchor_frame.csv (time matched, no ICP) have RMSE 0.140 m (multilateration +
// KF) to 0.211 m (EKF, UKF) on m2r.
TEST(EvalRealData, BielefeldM2rAuthorEstimatesMatchReadme) {
  const auto data = rtls::test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "bielefeld-twr" / "lab";
  io::Diagnostics diag(io::Policy::kStrict);
  auto truth = io::read_track(dir / "m2r.vicon.csv", diag);
  const double yaw = deg2rad(-179.1142);
  for (auto& p : truth) {
    const Vec3 q = p.p;
    p.p = {std::cos(yaw) * q.x() - std::sin(yaw) * q.y() + 2.4209,
           std::sin(yaw) * q.x() + std::cos(yaw) * q.y() + 2.8105, q.z()};
  }
  const auto ml = io::read_track(dir / "m2r.author_estimates.csv", diag, {.x = "ml_kf_x", .y = "ml_kf_y"});
  const auto ekf = io::read_track(dir / "m2r.author_estimates.csv", diag, {.x = "ekf_x", .y = "ekf_y"});
  ASSERT_EQ(ml.size(), 690u);
  const EvalReport r_ml = evaluate(ml, truth);
  const EvalReport r_ekf = evaluate(ekf, truth);
  EXPECT_EQ(r_ml.dims, 2);
  // 28 of the 690 estimates lie outside the Vicon time span.
  EXPECT_EQ(r_ml.pooled.n, 662);
  EXPECT_EQ(r_ml.counts.outside_span, 28);
  // Values from an independent re-implementation (Python, same definitions: linear interpolation of
  // truth at the estimate time, 2-D RMSE)...
  EXPECT_NEAR(r_ml.pooled.rmse_2d, 0.14073865598987725, 1e-12);
  EXPECT_NEAR(r_ekf.pooled.rmse_2d, 0.21242060152925682, 1e-12);
  // ...which agree with the README's rounded figures to within 2 mm (its exact matching rule is
  // not documented; nearest-sample matching gives 0.1419 / 0.2131).
  EXPECT_NEAR(r_ml.pooled.rmse_2d, 0.140, 0.002);
  EXPECT_NEAR(r_ekf.pooled.rmse_2d, 0.211, 0.002);
  // Rigid alignment can only lower the RMSE.
  const auto m = match_to_truth(ml, truth);
  const auto aligned = evaluate_aligned(m.points, AlignMode::kYaw, 2);
  ASSERT_TRUE(aligned);
  EXPECT_LE(aligned->report.pooled.rmse_2d, r_ml.pooled.rmse_2d);
}

}  // namespace
}  // namespace rtls::eval
