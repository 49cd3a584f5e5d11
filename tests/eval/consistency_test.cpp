// Coverage of the estimates' own ellipsoids and the large-error counts of rtls eval, on exact cases.
#include "rtls/eval/consistency.hpp"

#include <gtest/gtest.h>

#include "rtls/core/fix.hpp"

namespace rtls::eval {
namespace {

MatchedPoint at(const Vec3& error, const Mat3& cov, uint32_t flags = 0) {
  MatchedPoint p;
  p.truth = Vec3(1, 2, 3);
  p.estimate = p.truth + error;
  p.cov = cov;
  p.flags = flags;
  return p;
}

TEST(Consistency, CoverageCountsErrorsInsideTheirOwnEllipsoid) {
  const Mat3 cov = Mat3::Identity() * 0.01;  // σ = 0.1 m per axis
  // NEES 0, 9 (inside the 3-D 99 % quantile 11.34, outside the 95 % one 7.81), 25 (outside both),
  // and a 0.5 m error along the long axis of a correlated covariance (variance 0.5 there: NEES 0.5).
  Mat3 along;
  along << 0.26, 0.24, 0, 0.24, 0.26, 0, 0, 0, 0.01;  // eigenvalues 0.5 along (1,1,0)/√2, 0.02, 0.01
  const std::vector<MatchedPoint> pts{at(Vec3::Zero(), cov), at(Vec3(0.3, 0, 0), cov),
                                      at(Vec3(0, 0.5, 0), cov),
                                      at(Vec3(0.5, 0.5, 0) / std::sqrt(2.0), along)};
  const ConsistencyStats s = consistency(pts, 3);
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.coverage_95, 0.5);
  EXPECT_DOUBLE_EQ(s.coverage_99, 0.75);
  EXPECT_NEAR(s.mean_nees, (0.0 + 9.0 + 25.0 + 0.5) / 4 / 3, 1e-9);
  EXPECT_EQ(s.large, 0);
}

TEST(Consistency, TwoDimensionsUseTheHorizontalBlock) {
  Mat3 cov = Mat3::Identity() * 0.01;
  cov(2, 2) = 0.0;  // fixed height: z carries no variance
  // A 5 m height error does not count in 2-D; 0.25 m in x is NEES 6.25, inside 99 % (9.21) not 95 % (5.99).
  const std::vector<MatchedPoint> pts{at(Vec3(0.25, 0, 5.0), cov)};
  const ConsistencyStats s = consistency(pts, 2);
  EXPECT_EQ(s.n, 1);
  EXPECT_DOUBLE_EQ(s.coverage_95, 0.0);
  EXPECT_DOUBLE_EQ(s.coverage_99, 1.0);
  EXPECT_NEAR(s.mean_nees, 6.25 / 2, 1e-9);
  EXPECT_EQ(s.large, 0);
  // In 3-D the same fix claims certainty in z: outside every ellipsoid, no finite NEES.
  const ConsistencyStats s3 = consistency(pts, 3);
  EXPECT_EQ(s3.n, 1);
  EXPECT_DOUBLE_EQ(s3.coverage_99, 0.0);
  EXPECT_TRUE(std::isnan(s3.mean_nees));
  EXPECT_EQ(s3.large, 1);
}

TEST(Consistency, LargeErrorsOfUnflaggedFixesAreCountedApart) {
  const Mat3 none = Mat3::Constant(kNaN);
  const std::vector<MatchedPoint> pts{
      at(Vec3(1.5, 0, 0), none, fix_flag::kGated | fix_flag::kOutliers),  // routine flags: unflagged
      at(Vec3(0, 2.0, 0), none, fix_flag::kReinitialised),                // said so
      at(Vec3(0, 0, 1.2), none, fix_flag::kHighResidual),                 // said so
      at(Vec3(0.9, 0, 0), none)};                                         // below 1 m
  const ConsistencyStats s = consistency(pts, 3);
  EXPECT_EQ(s.n, 0);  // none states a covariance
  EXPECT_TRUE(std::isnan(s.coverage_99));
  EXPECT_EQ(s.large, 3);
  EXPECT_EQ(s.large_unflagged, 1);
  EXPECT_EQ(consistency(pts, 3, 0.5).large, 4);
}

}  // namespace
}  // namespace rtls::eval
