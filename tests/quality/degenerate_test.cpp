// Degenerate geometry, invalid input and the 2D fixed-height mode: a bound that does not exist is a
// status with non-finite numbers, never a finite-looking value.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/quality/dop.hpp"
#include "rtls/quality/measurement_set.hpp"

namespace rtls::quality {
namespace {

/// Four anchors in the plane z = 0.
AnchorSet planar() {
  return AnchorSet({{"a", {0, 0, 0}, 0}, {"b", {4, 0, 0}, 0}, {"c", {4, 4, 0}, 0}, {"d", {0, 4, 0}, 0}});
}

void expect_degenerate(const Crlb& b) {
  EXPECT_EQ(b.status, CrlbStatus::kDegenerate);
  EXPECT_FALSE(b.ok());
  EXPECT_FALSE(std::isfinite(b.rms));
  EXPECT_FALSE(b.cov.allFinite());
  EXPECT_FALSE(std::isfinite(b.sigma.x()));
  EXPECT_STRNE(b.message, "");
}

TEST(Degenerate, CoplanarAnchorsAndPointInThePlaneFor3dToa) {
  const AnchorSet anchors = planar();
  const MeasurementSet set = toa_set(anchors, 0.1);
  const Vec3 p(1.0, 2.5, 0.0);
  const Crlb b = crlb(anchors, set.view(), p, NoiseModel{});
  expect_degenerate(b);
  EXPECT_NEAR(std::abs(b.weak_direction.z()), 1.0, 1e-9);  // the plane's normal is unobservable
  const Dop d = dop(anchors, set.view(), p);
  EXPECT_EQ(d.status, CrlbStatus::kDegenerate);
  EXPECT_FALSE(std::isfinite(d.gdop));
  EXPECT_FALSE(std::isfinite(d.pdop));
}

TEST(Degenerate, SameLayoutIsFineInTwoDimensionsAndOffThePlane) {
  const AnchorSet anchors = planar();
  const MeasurementSet set = toa_set(anchors, 0.1);
  const Crlb flat = crlb(anchors, set.view(), {1.0, 2.5, 0.0}, NoiseModel{}, 2);
  ASSERT_TRUE(flat.ok()) << flat.message;
  EXPECT_EQ(flat.dims, 2);
  EXPECT_TRUE(std::isfinite(flat.rms));
  EXPECT_EQ(flat.sigma.z(), 0.0);
  EXPECT_EQ(flat.information.col(2).norm(), 0.0);
  // Above the plane the 3D bound exists (z is observable through the ranges' slopes).
  EXPECT_TRUE(crlb(anchors, set.view(), {1.0, 2.5, 1.5}, NoiseModel{}).ok());
}

TEST(Degenerate, TwoDimensionalBoundIsTheInverseOfTheXyBlock) {
  const AnchorSet anchors(
      {{"A1", {0, 0, 2.85}, 0}, {"A2", {0, 4, 0.5}, 0}, {"A3", {4, 4, 0.5}, 0}, {"A4", {4, 0, 0.5}, 0}});
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, 0.05);
  const Vec3 p(1.9, 2.1, 1.6);
  const Crlb b3 = crlb(anchors, set.view(), p, NoiseModel{});
  const Crlb b2 = crlb(anchors, set.view(), p, NoiseModel{}, 2);
  ASSERT_TRUE(b3.ok() && b2.ok());
  const Mat2 expected = b3.information.topLeftCorner<2, 2>().inverse();
  EXPECT_LT((b2.cov.topLeftCorner<2, 2>() - expected).norm(), 1e-12 * expected.norm());
  // Knowing z can only help: the 2D bound is below the x, y marginal of the 3D bound.
  EXPECT_LT(b2.sigma.x(), b3.sigma.x());
  EXPECT_LT(b2.sigma.y(), b3.sigma.y());
  const Dop d2 = dop(anchors, set.view(), p, 2);
  EXPECT_EQ(d2.vdop, 0.0);
  EXPECT_NEAR(d2.pdop, d2.hdop, 1e-15);
}

TEST(Degenerate, ThreeAnchorsCannotFixATdoaPositionIn3d) {
  const AnchorSet anchors({{"a", {0, 0, 3}, 0}, {"b", {5, 0, 1}, 0}, {"c", {0, 5, 1}, 0}});
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, 0.1);
  expect_degenerate(crlb(anchors, set.view(), {1.0, 1.0, 1.0}, NoiseModel{}));
  EXPECT_TRUE(crlb(anchors, set.view(), {1.0, 1.0, 1.0}, NoiseModel{}, 2).ok());
}

TEST(Degenerate, CoaxialAoaRaysLeaveTheLineUnobservable) {
  // Two sensors and the tag on one straight line: the distance along it is not observable.
  const AnchorSet sensors({{"s1", {0, 0, 3}, 0}, {"s2", {8, 4, 1}, 0}});
  const Vec3 p = Vec3(0, 0, 3) + 0.25 * (Vec3(8, 4, 1) - Vec3(0, 0, 3));
  const Crlb b = crlb(sensors, aoa_set(sensors, deg2rad(1.0)).view(), p, NoiseModel{});
  expect_degenerate(b);
  EXPECT_NEAR(std::abs(b.weak_direction.dot(Vec3(8, 4, -2).normalized())), 1.0, 1e-6);
}

TEST(Degenerate, EmptySetIsDegenerateAndATagOnAnAnchorDropsThatRow) {
  const AnchorSet anchors = planar();
  expect_degenerate(crlb(anchors, MeasurementView{}, {1, 1, 1}, NoiseModel{}));
  // Tag exactly on anchor a: its range row carries no information and is not counted.
  const Crlb b = crlb(anchors, toa_set(anchors, 0.1).view(), anchors.position(0), NoiseModel{}, 2);
  EXPECT_TRUE(b.ok());
  EXPECT_EQ(b.rows, 3);
}

TEST(Degenerate, InvalidInputIsReportedNotEvaluated) {
  const AnchorSet anchors = planar();
  const Vec3 p(1, 1, 1);
  // Unknown reference anchor: kept in the pairs so that validation refuses it.
  const Crlb bad_ref = crlb(anchors, tdoa_set_common_reference(anchors, 9, 0.1).view(), p, NoiseModel{});
  EXPECT_EQ(bad_ref.status, CrlbStatus::kInvalidInput);
  EXPECT_STREQ(bad_ref.message, "tdoa refers to an unknown anchor");
  EXPECT_FALSE(std::isfinite(bad_ref.rms));
  // σ = 0 means "NoiseModel default"; a zero default leaves no finite variance.
  NoiseModel no_default;
  no_default.range_sigma = 0.0;
  EXPECT_EQ(crlb(anchors, toa_set(anchors, 0.0).view(), p, no_default).status, CrlbStatus::kInvalidInput);
  EXPECT_TRUE(crlb(anchors, toa_set(anchors, 0.0).view(), p, NoiseModel{}).ok());  // default 0.10 m
  EXPECT_EQ(crlb(anchors, toa_set(anchors, -1.0).view(), p, NoiseModel{}).status, CrlbStatus::kInvalidInput);
  EXPECT_EQ(crlb(anchors, toa_set(anchors, 0.1).view(), Vec3(kNaN, 0, 0), NoiseModel{}).status,
            CrlbStatus::kInvalidInput);
  EXPECT_EQ(crlb(anchors, toa_set(anchors, 0.1).view(), p, NoiseModel{}, 4).status,
            CrlbStatus::kInvalidInput);
  EXPECT_EQ(dop(anchors, toa_set(anchors, 0.1).view(), p, 3, {.angle_sigma = 0.0}).status,
            CrlbStatus::kInvalidInput);
  EXPECT_EQ(crlb_from_fisher(nan_mat3()).status, CrlbStatus::kInvalidInput);
  EXPECT_STREQ(crlb_status_name(CrlbStatus::kDegenerate), "degenerate_geometry");
}

TEST(Degenerate, NearlyCoplanarIsFiniteAndLarge) {
  // Just above the plane the bound exists but is huge; it must not be called degenerate or be NaN.
  const AnchorSet anchors = planar();
  const Crlb b = crlb(anchors, toa_set(anchors, 0.1).view(), {1.0, 2.5, 0.01}, NoiseModel{});
  ASSERT_TRUE(b.ok());
  EXPECT_GT(b.sigma.z(), 10.0);
  EXPECT_TRUE(std::isfinite(b.rms));
}

}  // namespace
}  // namespace rtls::quality
