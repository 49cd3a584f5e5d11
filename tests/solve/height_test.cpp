// The height measurement (models/height_model.hpp) in the one-shot solvers and the CRLB: under
// ceiling-mounted anchors, whose geometry hardly sees z, a barometric height carries the vertical
// axis; GN, LM and the robust solver use it, their errors match the bound that includes it, and a
// height outlier is rejected by the robust solver like any other row.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "rtls/quality/crlb.hpp"
#include "rtls/solve/solvers.hpp"
#include "solve/mc_support.hpp"

namespace rtls {
namespace {

using quality::Crlb;
using quality::crlb;

// Six anchors on a 3 m ceiling with small height steps: VDOP is poor, HDOP good.
AnchorSet ceiling_anchors() {
  return AnchorSet({{"0", {0, 0, 3.0}, 0},
                    {"1", {10, 0, 2.9}, 0},
                    {"2", {10, 8, 3.0}, 0},
                    {"3", {0, 8, 2.9}, 0},
                    {"4", {5, 0, 3.0}, 0},
                    {"5", {5, 8, 2.9}, 0}});
}

TEST(HeightMeasurement, ExactHeightAndRangesGiveTheExactPosition) {
  const AnchorSet a = ceiling_anchors();
  const Vec3 truth(3.2, 5.1, 1.2);
  std::mt19937_64 rng(3);
  auto r = test::ranges(a, truth, 0.0, rng);
  const std::vector<HeightMeas> h{{.z = truth.z(), .sigma = 0.05}};
  SolveOptions o;
  o.initial = Vec3(5, 4, 0);
  for (auto solver : {solve_gn, solve_lm, solve_robust}) {
    const SolveResult res = solver(a, MeasurementView(r, {}, {}, h), o);
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_LT((res.p - truth).norm(), 1e-7);
    EXPECT_EQ(std::popcount(res.used), 7);  // six ranges and the height
  }
}

TEST(HeightMeasurement, SolversReachTheBoundThatIncludesIt) {
  const AnchorSet a = ceiling_anchors();
  const Vec3 truth(4.0, 3.0, 1.1);
  const double sr = 0.10, sh = 0.05;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, sh);
  auto r0 = test::ranges(a, truth, sr, rng);
  const std::vector<HeightMeas> h0{{.z = truth.z(), .sigma = sh}};
  const Crlb with = crlb(a, MeasurementView(r0, {}, {}, h0), truth, NoiseModel{});
  const Crlb without = crlb(a, MeasurementView(r0), truth, NoiseModel{});
  ASSERT_TRUE(with.ok() && without.ok());
  // The vertical bound is at most the height's own σ and far below the ranges' alone.
  EXPECT_LT(std::sqrt(with.cov(2, 2)), sh);
  EXPECT_LT(std::sqrt(with.cov(2, 2)), 0.5 * std::sqrt(without.cov(2, 2)));
  for (auto solver : {solve_gn, solve_lm, solve_robust}) {
    double sq = 0.0, sqz = 0.0;
    const int trials = 400;
    for (int k = 0; k < trials; ++k) {
      const auto r = test::ranges(a, truth, sr, rng);
      const std::vector<HeightMeas> h{{.z = truth.z() + n(rng), .sigma = sh}};
      SolveOptions o;
      o.initial = Vec3(5, 4, 1.5);
      const SolveResult res = solver(a, MeasurementView(r, {}, {}, h), o);
      ASSERT_TRUE(res.ok()) << res.message;
      sq += (res.p - truth).squaredNorm();
      sqz += (res.p.z() - truth.z()) * (res.p.z() - truth.z());
      // The reported covariance includes the height row.
      EXPECT_LT(std::sqrt(res.cov(2, 2)), sh);
    }
    const double rms = std::sqrt(sq / trials), bound = std::sqrt(with.cov.trace());
    EXPECT_LT(rms, 1.15 * bound);
    EXPECT_GT(rms, 0.85 * bound);
    EXPECT_LT(std::sqrt(sqz / trials), 1.2 * std::sqrt(with.cov(2, 2)));
  }
}

TEST(HeightMeasurement, FisherInformationGainsExactlyTheHeightRow) {
  // F = F_ranges + e_z e_zᵀ / σ_h²: the bound of the set with a height, inverted, minus the one
  // without it is diag(0, 0, 1/σ_h²).
  const AnchorSet a = ceiling_anchors();
  const Vec3 p(2.5, 6.0, 0.9);
  std::mt19937_64 rng(2);
  const auto r = test::ranges(a, p, 0.1, rng);
  const std::vector<HeightMeas> h{{.z = 0.0, .sigma = 0.25}};
  const Crlb with = crlb(a, MeasurementView(r, {}, {}, h), p, NoiseModel{});
  const Crlb without = crlb(a, MeasurementView(r), p, NoiseModel{});
  ASSERT_TRUE(with.ok() && without.ok());
  const Mat3 gain = with.cov.inverse() - without.cov.inverse();
  Mat3 expected = Mat3::Zero();
  expected(2, 2) = 1.0 / (0.25 * 0.25);
  EXPECT_LT((gain - expected).norm(), 1e-6 * expected.norm());
  // The default σ applies when the record gives none.
  const std::vector<HeightMeas> h0{{.z = 0.0}};
  const Crlb dflt = crlb(a, MeasurementView(r, {}, {}, h0), p, NoiseModel{});
  const double s = NoiseModel{}.height_sigma;
  EXPECT_NEAR((dflt.cov.inverse() - without.cov.inverse())(2, 2), 1.0 / (s * s), 1e-6 / (s * s));
}

TEST(HeightMeasurement, RobustSolverRejectsAHeightOutlier) {
  const AnchorSet a = ceiling_anchors();
  const Vec3 truth(6.0, 2.5, 1.3);
  std::mt19937_64 rng(5);
  const auto r = test::ranges(a, truth, 0.02, rng);
  const std::vector<HeightMeas> h{{.z = truth.z() + 2.0, .sigma = 0.05}};  // a door slammed: 2 m off
  SolveOptions o;
  o.initial = Vec3(5, 4, 1.5);
  o.loss = Loss::kTukey;
  const SolveResult rob = solve_robust(a, MeasurementView(r, {}, {}, h), o);
  ASSERT_TRUE(rob.ok()) << rob.message;
  EXPECT_NE(rob.flags & fix_flag::kOutliers, 0u);
  EXPECT_EQ((rob.used >> 6) & 1u, 0u);  // the height's bit (after the six ranges) is off
  EXPECT_LT((rob.p - truth).norm(), 0.2);
  const SolveResult gn = solve_gn(a, MeasurementView(r, {}, {}, h), o);
  ASSERT_TRUE(gn.ok());
  EXPECT_GT(std::abs(gn.p.z() - truth.z()), 0.3);  // least squares is pulled far by it
}

TEST(HeightMeasurement, InvalidHeightsAreRefusedWithAMessage) {
  const AnchorSet a = ceiling_anchors();
  std::mt19937_64 rng(1);
  const auto r = test::ranges(a, Vec3(3, 3, 1), 0.0, rng);
  const std::vector<HeightMeas> nan_h{{.z = kNaN}}, bad_sigma{{.z = 1.0, .sigma = -1.0}};
  const SolveResult x = solve_gn(a, MeasurementView(r, {}, {}, nan_h), SolveOptions{});
  EXPECT_EQ(x.status, SolveStatus::kInvalidInput);
  EXPECT_STREQ(x.message, "height is not finite");
  const SolveResult y = solve_gn(a, MeasurementView(r, {}, {}, bad_sigma), SolveOptions{});
  EXPECT_EQ(y.status, SolveStatus::kInvalidInput);
  EXPECT_STREQ(y.message, "height sigma/weight invalid");
}

}  // namespace
}  // namespace rtls
