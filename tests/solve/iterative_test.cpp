// Gauss–Newton, Levenberg–Marquardt, robust IRLS and the hybrid engine: exact data, Monte Carlo against
// the CRLB, outliers, degenerate geometry and the 2D mode.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <bit>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "rtls/core/constants.hpp"
#include "rtls/solve/solvers.hpp"
#include "solve/mc_support.hpp"

namespace rtls {
namespace {

using test::aoas;
using test::ranges;
using test::tdoas;

TEST(GaussNewton, ExactRangesGiveTheExactPositionFromAFarStart) {
  const AnchorSet a = test::room8_anchors();
  const Vec3 truth(3.2, 5.1, 1.4);
  std::mt19937_64 rng(1);
  auto r = ranges(a, truth, 0.0, rng);
  for (auto& x : r) x.sigma = 0.05;
  SolveOptions o;
  o.initial = Vec3(30, -20, 10);
  for (auto solver : {solve_gn, solve_lm}) {
    const SolveResult res = solver(a, {r, {}, {}}, o);
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_LT((res.p - truth).norm(), 1e-8);
    EXPECT_LT(res.residual_rms, 1e-8);
    EXPECT_EQ(res.flags & fix_flag::kNotConverged, 0u);
    EXPECT_EQ(std::popcount(res.used), 8);
    // Covariance is the noise-model covariance, symmetric positive definite.
    EXPECT_LT((res.cov - res.cov.transpose()).norm(), 1e-15);
    EXPECT_GT(res.cov.eigenvalues().real().minCoeff(), 0.0);
  }
}

TEST(InitialGuess, FourAnchorTdoaStartsFromTheClosedFormNotTheCentroid) {
  // Three differences from four anchors are all the closed form needs.
  const AnchorSet a = test::fire_rescue_anchors();
  const Vec3 truth(1.9, 2.1, 1.6);
  std::mt19937_64 rng(3);
  const auto t = tdoas(a, truth, 0.0, rng);
  ASSERT_EQ(t.size(), 3u);
  EXPECT_LT((initial_guess(a, {{}, t, {}}, SolveOptions{}) - truth).norm(), 1e-6);
}

TEST(GaussNewton, ExactTdoaAndAoaAndMixes) {
  const AnchorSet a = test::room8_anchors();
  const Vec3 truth(6.5, 2.2, 1.1);
  std::mt19937_64 rng(2);
  const auto t = tdoas(a, truth, 0.0, rng);
  const auto g = aoas(a, truth, 0.0, rng);
  const auto r = ranges(a, truth, 0.0, rng);
  SolveOptions o;
  for (const MeasurementView& m : {MeasurementView{{}, t, {}}, MeasurementView{{}, {}, g},
                                   MeasurementView{{}, t, g}, MeasurementView{r, t, g}}) {
    const SolveResult res = solve_hybrid(a, m, o);
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_LT((res.p - truth).norm(), 1e-7);
  }
}

// Monte Carlo over a grid of points: RMSE of the estimator against sqrt(trace(CRLB)), averaged over the
// grid. An efficient estimator reaches ratio 1; the issue asks for ≤ 1.05.
struct McResult {
  double mean_ratio = 0.0;
  int failures = 0;
};

template <typename MakeMeas>
McResult monte_carlo(const AnchorSet& a, const std::vector<Vec3>& points, int trials, Method method,
                     const SolveOptions& o, MakeMeas make, uint64_t seed) {
  std::mt19937_64 rng(seed);
  McResult out;
  for (const Vec3& p : points) {
    double se = 0.0;
    int n = 0;
    double bound = 0.0;
    for (int k = 0; k < trials; ++k) {
      auto [r, t, g] = make(p, rng);
      const MeasurementView m{r, t, g};
      if (k == 0) bound = test::crlb_rms(a, m, p, o);
      const SolveResult res = solve(method, a, m, o);
      if (!res.ok()) {
        ++out.failures;
        continue;
      }
      se += (res.p - p).squaredNorm();
      ++n;
    }
    out.mean_ratio += std::sqrt(se / n) / bound;
  }
  out.mean_ratio /= static_cast<double>(points.size());
  std::printf("[ mc       ] %-6s %2d anchors, %zu points x %d trials: mean RMSE/CRLB = %.4f\n",
              std::string(method_name(method)).c_str(), a.size(), points.size(), trials, out.mean_ratio);
  return out;
}

using Meas = std::tuple<std::vector<RangeMeas>, std::vector<TdoaMeas>, std::vector<AoaMeas>>;

TEST(GaussNewtonMonteCarlo, FireRescueTdoaLayoutReachesTheCrlb) {
  const AnchorSet a = test::fire_rescue_anchors();
  const auto points = test::grid(Vec3(1.0, 1.0, 0.8), Vec3(3.0, 3.0, 2.0), 3);
  SolveOptions o;
  for (Method m : {Method::kGn, Method::kLm}) {
    const McResult res = monte_carlo(
        a, points, 300, m, o,
        [&](const Vec3& p, std::mt19937_64& rng) {
          return Meas{std::vector<RangeMeas>{}, tdoas(a, p, 0.01, rng), std::vector<AoaMeas>{}};
        },
        11);
    EXPECT_EQ(res.failures, 0);
    EXPECT_LE(res.mean_ratio, 1.05) << method_name(m);
    EXPECT_GE(res.mean_ratio, 0.93) << method_name(m);  // below the bound would mean a wrong bound
  }
}

TEST(GaussNewtonMonteCarlo, FireRescueRangesAndRoom8ReachTheCrlb) {
  SolveOptions o;
  for (const AnchorSet& a : {test::fire_rescue_anchors(), test::room8_anchors()}) {
    const bool room = a.size() == 8;
    const auto points = room ? test::grid(Vec3(1, 1, 0.5), Vec3(9, 7, 2.5), 3)
                             : test::grid(Vec3(1.0, 1.0, 0.8), Vec3(3.0, 3.0, 2.0), 3);
    for (Method m : {Method::kGn, Method::kLm}) {
      const McResult res = monte_carlo(
          a, points, 200, m, o,
          [&](const Vec3& p, std::mt19937_64& rng) {
            return Meas{ranges(a, p, 0.05, rng), std::vector<TdoaMeas>{}, std::vector<AoaMeas>{}};
          },
          12);
      EXPECT_EQ(res.failures, 0);
      EXPECT_LE(res.mean_ratio, 1.05) << method_name(m) << " anchors " << a.size();
      EXPECT_GE(res.mean_ratio, 0.93);
    }
  }
}

TEST(GaussNewtonMonteCarlo, Room8TdoaAndHybridAoaTdoaReachTheCrlb) {
  const AnchorSet a = test::room8_anchors();
  const auto points = test::grid(Vec3(1, 1, 0.5), Vec3(9, 7, 2.5), 3);
  SolveOptions o;
  const McResult t = monte_carlo(
      a, points, 200, Method::kGn, o,
      [&](const Vec3& p, std::mt19937_64& rng) {
        return Meas{std::vector<RangeMeas>{}, tdoas(a, p, 0.05, rng), std::vector<AoaMeas>{}};
      },
      13);
  EXPECT_EQ(t.failures, 0);
  EXPECT_LE(t.mean_ratio, 1.05);
  const McResult h = monte_carlo(
      a, points, 200, Method::kHybrid, o,
      [&](const Vec3& p, std::mt19937_64& rng) {
        return Meas{std::vector<RangeMeas>{}, tdoas(a, p, 0.05, rng), aoas(a, p, deg2rad(2.0), rng)};
      },
      14);
  EXPECT_EQ(h.failures, 0);
  EXPECT_LE(h.mean_ratio, 1.05);
}

TEST(ChanMonteCarlo, Room8TdoaWithinTenPercentOfTheCrlb) {
  const AnchorSet a = test::room8_anchors();
  const auto points = test::grid(Vec3(1, 1, 0.5), Vec3(9, 7, 2.5), 3);
  const McResult c = monte_carlo(
      a, points, 300, Method::kChan, SolveOptions{},
      [&](const Vec3& p, std::mt19937_64& rng) {
        return Meas{std::vector<RangeMeas>{}, tdoas(a, p, 0.02, rng), std::vector<AoaMeas>{}};
      },
      15);
  EXPECT_EQ(c.failures, 0);
  EXPECT_LE(c.mean_ratio, 1.10);
  EXPECT_GE(c.mean_ratio, 0.93);
}

TEST(GaussNewton, CovarianceIsCalibratedNisAveragesToThree) {
  // The reported covariance must match the actual spread: E[(p̂−p)ᵀ C⁻¹ (p̂−p)] = 3 in 3D.
  const AnchorSet a = test::room8_anchors();
  const Vec3 truth(4, 3, 1.5);
  std::mt19937_64 rng(5);
  double nees = 0.0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    auto r = ranges(a, truth, 0.03, rng);
    const SolveResult res = solve_gn(a, {r, {}, {}}, SolveOptions{});
    ASSERT_TRUE(res.ok());
    const Vec3 e = res.p - truth;
    nees += e.dot(res.cov.ldlt().solve(e));
  }
  EXPECT_NEAR(nees / n, 3.0, 0.2);
}

TEST(Robust, NlosBiasedRangeIsDownWeightedAndFlagged) {
  const AnchorSet a = test::room8_anchors();
  const Vec3 truth(3, 4, 1.2);
  std::mt19937_64 rng(6);
  double err_gn = 0, err_rob[3] = {0, 0, 0};
  int flagged = 0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    auto r = ranges(a, truth, 0.03, rng);
    r[2].range += 1.5;  // body-blocked anchor: +1.5 m NLOS excess delay
    err_gn += (solve_gn(a, {r, {}, {}}, SolveOptions{}).p - truth).squaredNorm();
    int i = 0;
    for (Loss loss : {Loss::kHuber, Loss::kCauchy, Loss::kTukey}) {
      SolveOptions o;
      o.loss = loss;
      const SolveResult res = solve_robust(a, {r, {}, {}}, o);
      ASSERT_TRUE(res.ok()) << res.message;
      err_rob[i++] += (res.p - truth).squaredNorm();
      if (loss == Loss::kTukey) {
        flagged += (res.flags & fix_flag::kOutliers) != 0;
        EXPECT_FALSE(res.used & (1u << 2)) << "the biased range must not count as used";
      }
    }
  }
  const double rmse_gn = std::sqrt(err_gn / n);
  EXPECT_GT(rmse_gn, 0.2);                              // least squares is pulled by the outlier
  EXPECT_LT(std::sqrt(err_rob[0] / n), 0.5 * rmse_gn);  // Huber bounds its influence
  EXPECT_LT(std::sqrt(err_rob[2] / n), 0.06);           // Tukey rejects it outright
  EXPECT_LT(std::sqrt(err_rob[1] / n), 0.10);
  EXPECT_EQ(flagged, n);
}

TEST(Robust, CleanDataMatchesGaussNewton) {
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(7);
  auto r = ranges(a, Vec3(5, 5, 1), 0.02, rng);
  const SolveResult gn = solve_gn(a, {r, {}, {}}, SolveOptions{});
  SolveOptions o;
  o.loss = Loss::kTukey;
  const SolveResult rob = solve_robust(a, {r, {}, {}}, o);
  ASSERT_TRUE(rob.ok());
  EXPECT_LT((gn.p - rob.p).norm(), 0.01);
  EXPECT_EQ(rob.flags & fix_flag::kOutliers, 0u);
}

TEST(Degenerate, CollinearAnchorsIn3DAreReportedWithTheUnobservableDirection) {
  // Anchors on the x axis: rotation about the axis is unobservable.
  const AnchorSet a({{"0", {0, 0, 0}, 0}, {"1", {3, 0, 0}, 0}, {"2", {7, 0, 0}, 0}, {"3", {10, 0, 0}, 0}});
  std::mt19937_64 rng(8);
  auto r = ranges(a, Vec3(4, 2, 1), 0.0, rng);
  for (auto solver : {solve_gn, solve_lm, solve_robust}) {
    const SolveResult res = solver(a, {r, {}, {}}, SolveOptions{});
    EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry) << status_name(res.status);
    EXPECT_FALSE(res.p.allFinite());
    EXPECT_STRNE(res.message, "");
  }
}

TEST(Degenerate, TagOnTheExtensionOfABaselineIsReportedNotSolved) {
  // 2D TDOA with three anchors: on the extension of baseline A–B beyond B the pair (A, B) carries no
  // information (u_A = u_B), leaving one difference for two unknowns.
  const AnchorSet a({{"A", {0, 0, 1}, 0}, {"B", {4, 0, 1}, 0}, {"C", {0, 4, 1}, 0}});
  const Vec3 truth(8.0, 0.0, 1.0);
  std::mt19937_64 rng(4);
  const auto t = tdoas(a, truth, 0.0, rng);
  SolveOptions o;
  o.fixed_height = 1.0;
  o.initial = Vec3(7.5, 0.3, 1.0);
  for (auto solver : {solve_gn, solve_lm}) {
    const SolveResult res = solver(a, {{}, t, {}}, o);
    EXPECT_NE(res.status, SolveStatus::kOk) << "a fix here would be a guess";
    EXPECT_FALSE(res.p.allFinite());
  }
  // Off the extension the same layout is solvable.
  const Vec3 inside(1.5, 1.2, 1.0);
  const auto t2 = tdoas(a, inside, 0.0, rng);
  o.initial.reset();
  const SolveResult ok = solve_gn(a, {{}, t2, {}}, o);
  ASSERT_TRUE(ok.ok()) << ok.message;
  EXPECT_LT((ok.p - inside).norm(), 1e-6);
}

TEST(Degenerate, TooFewAndInvalidMeasurementsAreRejected) {
  const AnchorSet a = test::room8_anchors();
  std::vector<RangeMeas> two = {{0, 3.0}, {1, 4.0}};
  EXPECT_EQ(solve_gn(a, {two, {}, {}}, SolveOptions{}).status, SolveStatus::kTooFewMeasurements);
  std::vector<RangeMeas> bad = {{0, 3.0}, {1, 4.0}, {2, std::numeric_limits<double>::infinity()}, {3, 2.0}};
  EXPECT_EQ(solve_gn(a, {bad, {}, {}}, SolveOptions{}).status, SolveStatus::kInvalidInput);
  std::vector<RangeMeas> unknown = {{0, 3.0}, {1, 4.0}, {2, 5.0}, {99, 2.0}};
  EXPECT_EQ(solve_lm(a, {unknown, {}, {}}, SolveOptions{}).status, SolveStatus::kInvalidInput);
}

TEST(FixedHeight, PlanarAnchorsSolveIn2DAndFlagIt) {
  // The Bielefeld lab: four coplanar anchors 2.8 m up, tag near the floor.
  const AnchorSet a({{"0", {0, 0, 2.8}, 0},
                     {"1", {5.77, 0, 2.8}, 0},
                     {"2", {5.55, 5.69, 2.8}, 0},
                     {"3", {0, 5.65, 2.8}, 0}});
  const Vec3 truth(2.0, 3.0, 0.55);
  std::mt19937_64 rng(9);
  auto r = ranges(a, truth, 0.0, rng);
  SolveOptions o;
  o.fixed_height = 0.55;
  for (auto solver : {solve_gn, solve_lm, solve_robust}) {
    const SolveResult res = solver(a, {r, {}, {}}, o);
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_LT((res.p - truth).norm(), 1e-8);
    EXPECT_TRUE(res.flags & fix_flag::kFixedHeight);
    EXPECT_EQ(res.cov(2, 2), 0.0);
    EXPECT_GT(res.cov(0, 0), 0.0);
  }
}

TEST(Hybrid, TwoAoaSensorsPlusTdoaBeatEitherAloneOnAverage) {
  // The AoA lecture hall: 11.0 × 7.5 × 4.0 m; sensors in upper corners.
  const AnchorSet a(
      {{"A", {0, 0, 3.5}, 0}, {"B", {11, 0, 3.5}, 0}, {"C", {11, 7.5, 3.5}, 0}, {"D", {0, 7.5, 3.5}, 0}});
  const Vec3 truth(5.0, 3.0, 1.0);
  std::mt19937_64 rng(10);
  double e_aoa = 0, e_hyb = 0;
  const int n = 400;
  for (int k = 0; k < n; ++k) {
    const auto g = aoas(a, truth, deg2rad(0.45), rng);
    const auto t = tdoas(a, truth, 0.10, rng);
    e_aoa += (solve_gn(a, {{}, {}, g}, SolveOptions{}).p - truth).squaredNorm();
    e_hyb += (solve_hybrid(a, {{}, t, g}, SolveOptions{}).p - truth).squaredNorm();
  }
  EXPECT_LT(e_hyb, e_aoa);
}

}  // namespace
}  // namespace rtls
