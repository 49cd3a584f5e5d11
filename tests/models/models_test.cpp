// Measurement models: conventions and analytic Jacobians against central finite differences.
#include <gtest/gtest.h>

#include <random>

#include "rtls/core/constants.hpp"
#include "rtls/models/aoa_model.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/models/tdoa_model.hpp"

namespace rtls::models {
namespace {

template <typename F>
Row3 numeric_gradient(F f, const Vec3& p, double h = 1e-6) {
  Row3 g;
  for (int i = 0; i < 3; ++i) {
    Vec3 a = p, b = p;
    a(i) += h;
    b(i) -= h;
    g(i) = (f(a) - f(b)) / (2 * h);
  }
  return g;
}

class RandomPoints : public ::testing::Test {
 protected:
  std::mt19937_64 rng{42};
  Vec3 random_point(double scale = 5.0) {
    std::uniform_real_distribution<double> u(-scale, scale);
    return {u(rng), u(rng), u(rng)};
  }
};

TEST_F(RandomPoints, RangeJacobianMatchesFiniteDifferences) {
  for (int k = 0; k < 200; ++k) {
    const Vec3 p = random_point(), a = random_point();
    const auto pred = predict_range(p, a);
    ASSERT_TRUE(pred.valid);
    EXPECT_NEAR(pred.value, (p - a).norm(), 1e-12);
    const Row3 num = numeric_gradient([&](const Vec3& x) { return (x - a).norm(); }, p);
    EXPECT_LT((pred.jacobian - num).norm(), 1e-7);
  }
}

TEST(RangeModel, TagOnTheAnchorIsInvalidNotNaN) {
  const auto pred = predict_range(Vec3(1, 2, 3), Vec3(1, 2, 3));
  EXPECT_FALSE(pred.valid);
  EXPECT_TRUE(pred.jacobian.allFinite());
}

TEST(TdoaModel, SignConventionIsDistanceToBMinusDistanceToA) {
  // ddiff(A, B) = |p − B| − |p − A|: a tag next to A has a positive difference.
  const Vec3 a(0, 0, 0), b(10, 0, 0), p(1, 0, 0);
  EXPECT_DOUBLE_EQ(predict_tdoa(p, a, b).value, 9.0 - 1.0);
  EXPECT_TRUE(tdoa_physically_possible(8.0, a, b));
  EXPECT_FALSE(tdoa_physically_possible(10.5, a, b));
}

TEST_F(RandomPoints, TdoaJacobianMatchesFiniteDifferences) {
  for (int k = 0; k < 200; ++k) {
    const Vec3 p = random_point(), a = random_point(), b = random_point();
    const auto pred = predict_tdoa(p, a, b);
    const Row3 num = numeric_gradient([&](const Vec3& x) { return (x - b).norm() - (x - a).norm(); }, p);
    EXPECT_LT((pred.jacobian - num).norm(), 1e-7);
  }
}

TEST(AoaModel, DirectionConventionAzimuthFromXElevationFromZ) {
  // Straight up is elevation 0; horizontal along +Y is azimuth π/2, elevation π/2.
  EXPECT_LT((aoa_direction(0.3, 0.0) - Vec3(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((aoa_direction(kPi / 2, kPi / 2) - Vec3(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((aoa_direction(kPi, kPi / 2) - Vec3(-1, 0, 0)).norm(), 1e-15);
  // The AoA paper's eq. 5 misprints u_z as cos θ; with cos φ the vector is a unit vector for any angles.
  for (double th = -3.0; th < 3.0; th += 0.7)
    for (double ph = 0.1; ph < 3.1; ph += 0.5) EXPECT_NEAR(aoa_direction(th, ph).norm(), 1.0, 1e-15);
  // A ceiling sensor sees a tag below it at φ > 90°.
  const auto pred = predict_aoa(Vec3(1, 1, 0), Vec3(0, 0, 3));
  EXPECT_GT(pred.value(1), kPi / 2);
  EXPECT_NEAR(pred.value(0), kPi / 4, 1e-12);
}

TEST_F(RandomPoints, AoaPredictionInvertsDirectionAndJacobianMatches) {
  for (int k = 0; k < 200; ++k) {
    const Vec3 p = random_point(), s = random_point();
    const auto pred = predict_aoa(p, s);
    ASSERT_TRUE(pred.valid);
    const Vec3 u = aoa_direction(pred.value(0), pred.value(1));
    EXPECT_LT((u - (p - s).normalized()).norm(), 1e-12);
    const Row3 num_az =
        numeric_gradient([&](const Vec3& x) { return std::atan2(x.y() - s.y(), x.x() - s.x()); }, p);
    const Row3 num_el = numeric_gradient(
        [&](const Vec3& x) {
          const Vec3 d = x - s;
          return std::acos(d.z() / d.norm());
        },
        p);
    EXPECT_LT((pred.jacobian.row(0) - num_az).norm(), 1e-6);
    EXPECT_LT((pred.jacobian.row(1) - num_el).norm(), 1e-6);
  }
}

TEST(AoaModel, AngleWrapKeepsResidualsSmallAcrossPi) {
  EXPECT_NEAR(wrap_angle(kPi - 0.01 - (-kPi + 0.01)), -0.02, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
}

TEST(NoiseCovariance, CommonReferenceTdoaIsSigmaSquaredTimesIPlusOnes) {
  // Three differences against anchor 0, each of σ_diff = √2·σ_arr: Q = σ_arr²(I + 11ᵀ).
  const double s_arr = 0.01;
  std::vector<TdoaMeas> t = {{0, 1, 0.0, std::sqrt(2.0) * s_arr},
                             {0, 2, 0.0, std::sqrt(2.0) * s_arr},
                             {0, 3, 0.0, std::sqrt(2.0) * s_arr}};
  RowsSquare q;
  noise_covariance(MeasurementView{{}, t, {}}, NoiseModel{}, q);
  Eigen::Matrix3d expected = s_arr * s_arr * (Eigen::Matrix3d::Identity() + Eigen::Matrix3d::Ones());
  EXPECT_LT((q - expected).norm(), 1e-15);
}

TEST(NoiseCovariance, ChainedPairsAreNegativelyCorrelatedAndIndependentOptionIsDiagonal) {
  std::vector<TdoaMeas> t = {{0, 1, 0.0, 0.2}, {1, 2, 0.0, 0.2}};
  RowsSquare q;
  noise_covariance(MeasurementView{{}, t, {}}, NoiseModel{}, q);
  EXPECT_NEAR(q(0, 1), -0.02, 1e-15);  // anchor 1 is B of the first and A of the second
  NoiseModel ind;
  ind.tdoa_noise = TdoaNoise::kIndependent;
  noise_covariance(MeasurementView{{}, t, {}}, ind, q);
  EXPECT_EQ(q(0, 1), 0.0);
  EXPECT_NEAR(q(1, 1), 0.04, 1e-15);
}

TEST(Validate, NamesTheProblem) {
  AnchorSet anchors({{"a", {0, 0, 0}, 0}, {"b", {1, 0, 0}, 0}});
  std::vector<RangeMeas> bad_index = {{5, 1.0}};
  EXPECT_STREQ(validate(anchors, {bad_index, {}, {}}), "range refers to an unknown anchor");
  std::vector<RangeMeas> nan_range = {{0, std::nan("")}};
  EXPECT_STREQ(validate(anchors, {nan_range, {}, {}}), "range is not finite");
  std::vector<TdoaMeas> same = {{1, 1, 0.0}};
  EXPECT_STREQ(validate(anchors, {{}, same, {}}), "tdoa pair uses the same anchor twice");
  std::vector<AoaMeas> el = {{0, 0.0, -0.1}};
  EXPECT_NE(validate(anchors, {{}, {}, el}), nullptr);
  std::vector<RangeMeas> ok = {{0, 1.0}, {1, 2.0}};
  EXPECT_EQ(validate(anchors, {ok, {}, {}}), nullptr);
}

}  // namespace
}  // namespace rtls::models
