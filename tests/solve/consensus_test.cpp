// The consensus fix (solve/consensus.cpp): blocked anchors are left out and named in the used bits, clean
// data give the robust fit, and too few measurements to check anything fall back and say so.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>
#include <vector>

#include "rtls/solve/solvers.hpp"
#include "solve/mc_support.hpp"

namespace rtls {
namespace {

using test::ranges;
using test::tdoas;

// A tag position in the room, drawn in a fixed order (the order of a constructor's arguments is not).
Vec3 draw_in_room(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(1.0, 9.0), uy(1.0, 7.0), uz(0.5, 2.5);
  const double x = ux(rng), y = uy(rng);
  return {x, y, uz(rng)};
}

TEST(Consensus, TwoBlockedAnchorsAreLeftOutWhereTheIrlsFitIsPulled) {
  // Eight anchors, two of them blocked (+1 to +3 m of excess path) at random positions in the room:
  // the IRLS fit from the closed-form start is pulled by two outliers of eight, the consensus is not.
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> excess(1.0, 3.0);
  std::uniform_int_distribution<int> pick(0, 7);
  double se_consensus = 0.0, se_robust = 0.0, se_oracle = 0.0;
  int named = 0, as_oracle = 0;
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    const Vec3 truth = draw_in_room(rng);
    auto r = ranges(a, truth, 0.03, rng);
    const int b1 = pick(rng);
    int b2 = pick(rng);
    while (b2 == b1) b2 = pick(rng);
    r[static_cast<size_t>(b1)].range += excess(rng);
    r[static_cast<size_t>(b2)].range += excess(rng);
    const SolveResult c = solve_consensus(a, {r, {}, {}}, SolveOptions{});
    ASSERT_TRUE(c.ok()) << c.message;
    se_consensus += (c.p - truth).squaredNorm();
    se_robust += (solve_robust(a, {r, {}, {}}, SolveOptions{}).p - truth).squaredNorm();
    // The oracle: the robust fit to the six ranges that are not blocked.
    std::vector<RangeMeas> good;
    for (int i = 0; i < 8; ++i)
      if (i != b1 && i != b2) good.push_back(r[static_cast<size_t>(i)]);
    const Vec3 oracle = solve_robust(a, {good, {}, {}}, SolveOptions{}).p;
    se_oracle += (oracle - truth).squaredNorm();
    as_oracle += (c.p - oracle).norm() < 0.02;
    const uint64_t bad = (uint64_t{1} << b1) | (uint64_t{1} << b2);
    named += (c.used & bad) == 0 && std::popcount(c.used) == 6 && (c.flags & fix_flag::kOutliers);
    EXPECT_TRUE(c.cov.allFinite());
  }
  const double rmse_c = std::sqrt(se_consensus / n), rmse_r = std::sqrt(se_robust / n);
  // Measured: the oracle's answer within 2 cm in 196 of 200 draws, RMSE 0.076 m against the oracle's
  // 0.063 m (a few draws where another pair explains the data as well); IRLS 1.80 m. (Another seed
  // order: 198, 0.062 against 0.062 m.)
  EXPECT_GE(as_oracle, n * 95 / 100);
  EXPECT_LT(rmse_c, 1.5 * std::sqrt(se_oracle / n));
  EXPECT_GT(rmse_r, 3.0 * rmse_c);
  EXPECT_GE(named, n * 95 / 100);  // the two blocked anchors, and only they, are out
}

TEST(Consensus, ATdoaAnchorThatIsBlockedIsLeftOut) {
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(42);
  double se = 0.0;
  int named = 0;
  const int n = 100;
  for (int k = 0; k < n; ++k) {
    const Vec3 truth(2.0 + 0.06 * k, 3.0, 1.5);
    auto d = tdoas(a, truth, 0.03, rng);  // against anchor 0
    for (auto& x : d)
      if (x.anchor_b == 5) x.ddiff += 1.5;
    const SolveResult c = solve_consensus(a, {{}, d, {}}, SolveOptions{});
    ASSERT_TRUE(c.ok()) << c.message;
    se += (c.p - truth).squaredNorm();
    named += std::popcount(c.used) == 6 && (c.used & (uint64_t{1} << 4)) == 0;  // row 4 is anchor 5's
  }
  EXPECT_LT(std::sqrt(se / n), 0.10);
  EXPECT_GE(named, 95);
}

TEST(Consensus, CleanDataCostLittleAgainstTheRobustFit) {
  // Without outliers the χ² of the fit to everything passes its 99.9 % test nearly always, and that fit
  // is the answer.
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(43);
  double se_c = 0.0, se_r = 0.0;
  int same = 0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    const Vec3 truth = draw_in_room(rng);
    const auto r = ranges(a, truth, 0.05, rng);
    const SolveResult c = solve_consensus(a, {r, {}, {}}, SolveOptions{});
    const SolveResult rob = solve_robust(a, {r, {}, {}}, SolveOptions{});
    ASSERT_TRUE(c.ok() && rob.ok());
    se_c += (c.p - truth).squaredNorm();
    se_r += (rob.p - truth).squaredNorm();
    same += (c.p - rob.p).norm() < 1e-9 && c.used == rob.used && c.flags == rob.flags;
  }
  EXPECT_GE(same, n * 98 / 100);  // the χ² test at 99.9 % passes, and the fit to everything is kept
  EXPECT_LT(std::sqrt(se_c / n), 1.1 * std::sqrt(se_r / n));
}

TEST(Consensus, WithTooFewRowsToExcludeAnythingItIsTheRobustFitFlaggedFallback) {
  // Four ranges in 3-D: one row of redundancy. Clean, the χ² test passes; with a blocked anchor it
  // fails, and no subset keeps enough rows to be checked against the rest.
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(44);
  auto r = ranges(a, Vec3(4, 4, 1), 0.02, rng);
  r.resize(4);
  const SolveResult clean = solve_consensus(a, {r, {}, {}}, SolveOptions{});
  ASSERT_TRUE(clean.ok()) << clean.message;
  EXPECT_FALSE(clean.flags & fix_flag::kFallback);
  r[1].range += 2.0;
  const SolveResult c = solve_consensus(a, {r, {}, {}}, SolveOptions{});
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_TRUE(c.flags & fix_flag::kFallback);
  EXPECT_LT((c.p - solve_robust(a, {r, {}, {}}, SolveOptions{}).p).norm(), 1e-9);
}

TEST(Consensus, BadInputIsRefusedWithAReason) {
  const AnchorSet a = test::room8_anchors();
  std::mt19937_64 rng(45);
  auto r = ranges(a, Vec3(4, 4, 1), 0.02, rng);
  r[3].range = std::nan("");
  const SolveResult bad = solve_consensus(a, {r, {}, {}}, SolveOptions{});
  EXPECT_FALSE(bad.ok());
  EXPECT_STRNE(bad.message, "");
  r.resize(2);
  r[0].range = 3.0;
  r[1].range = 4.0;
  const SolveResult few = solve_consensus(a, {r, {}, {}}, SolveOptions{});
  EXPECT_EQ(few.status, SolveStatus::kTooFewMeasurements);
}

}  // namespace
}  // namespace rtls
