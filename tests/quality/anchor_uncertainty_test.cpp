#include "rtls/quality/anchor_uncertainty.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rtls/quality/measurement_set.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::quality {
namespace {

AnchorSet square() {
  return AnchorSet({{"0", Vec3(0, 0, 0.5), 0},
                    {"1", Vec3(6, 0, 2.8), 0},
                    {"2", Vec3(6, 5, 0.4), 0},
                    {"3", Vec3(0, 5, 2.9), 0},
                    {"4", Vec3(3, 2.5, 3.0), 0}});
}

TEST(AnchorUncertainty, ZeroAnchorCovarianceIsTheOrdinaryBound) {
  const AnchorSet a = square();
  const MeasurementSet set = tdoa_set_common_reference(a, 0, 0.05);
  const std::vector<Mat3> zero(5, Mat3::Zero());
  const auto b = crlb_with_anchor_uncertainty(a, set.view(), Vec3(2, 2, 1), NoiseModel{}, zero);
  ASSERT_TRUE(b.ok());
  EXPECT_NEAR(b.with_anchors.rms, b.known.rms, 1e-12);
  EXPECT_NEAR(b.exact_assumed_rms, b.known.rms, 1e-12);
}

TEST(AnchorUncertainty, RangeAnchorErrorActsLikeExtraRangeVariance) {
  // A range only sees the anchor error along the line of sight: σ_eff² = σ² + uᵀ Σ_a u.
  const AnchorSet a = square();
  const Vec3 p(2, 1.5, 1.2);
  MeasurementSet set = toa_set(a, 0.1);
  std::vector<Mat3> cov(5, Mat3::Zero());
  cov[2] = Mat3::Identity() * 0.2 * 0.2;
  const auto b = crlb_with_anchor_uncertainty(a, set.view(), p, NoiseModel{}, cov);
  set.ranges[2].sigma = std::sqrt(0.1 * 0.1 + 0.2 * 0.2);
  const Crlb inflated = crlb(a, set.view(), p, NoiseModel{});
  EXPECT_NEAR(b.with_anchors.rms, inflated.rms, 1e-10);
  EXPECT_GT(b.with_anchors.rms, b.known.rms);
  EXPECT_GE(b.exact_assumed_rms, b.with_anchors.rms - 1e-12);  // the mismatched WLS cannot beat the bound
}

TEST(AnchorUncertainty, MonteCarloOfTheSolverThatIgnoresAnchorErrors) {
  const AnchorSet nominal = square();
  const Vec3 p(2.5, 2.0, 1.3);
  const MeasurementSet set = toa_set(nominal, 0.05);
  std::vector<Mat3> cov(5, Mat3::Identity() * 0.1 * 0.1);
  const auto b = crlb_with_anchor_uncertainty(nominal, set.view(), p, NoiseModel{}, cov);
  ASSERT_TRUE(b.ok());
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, 1.0);
  const int n = 2000;
  double se = 0;
  for (int k = 0; k < n; ++k) {
    std::vector<RangeMeas> r = set.ranges;
    for (auto& m : r) {
      const Vec3 true_anchor = nominal.position(m.anchor) + 0.1 * Vec3(g(rng), g(rng), g(rng));
      m.range = (p - true_anchor).norm() + 0.05 * g(rng);
    }
    SolveOptions o;
    o.initial = p;
    const SolveResult s = solve_gn(nominal, {r, {}, {}}, o);
    ASSERT_TRUE(s.ok());
    se += (s.p - p).squaredNorm() / n;
  }
  EXPECT_NEAR(std::sqrt(se) / b.exact_assumed_rms, 1.0, 0.06);
  EXPECT_GT(b.exact_assumed_rms, 1.5 * b.known.rms);
}

TEST(AnchorUncertainty, WrongCovarianceCountIsInvalid) {
  const AnchorSet a = square();
  const std::vector<Mat3> two(2, Mat3::Zero());
  const auto b = crlb_with_anchor_uncertainty(a, toa_set(a, 0.1).view(), Vec3(1, 1, 1), NoiseModel{}, two);
  EXPECT_EQ(b.with_anchors.status, CrlbStatus::kInvalidInput);
}

}  // namespace
}  // namespace rtls::quality
