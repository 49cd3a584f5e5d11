// The consensus search of inter-anchor calibration (src/calib/layout_search.hpp): blocked pairs found
// and flagged exactly, the answer of a fit that knows them, ambiguous layouts reported as such, and a σ
// that covers the error. Monte Carlo sizes: RTLS_CALIB_TRIALS.
#include "calib/layout_search.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>

#include "calib/calib_sim.hpp"
#include "rtls/calib/anchor_calibration.hpp"

namespace rtls::calib {
namespace {

using test::eight_anchors;
using test::survey;

int trials_or(int fallback) {
  const char* env = std::getenv("RTLS_CALIB_TRIALS");
  return env ? std::max(1, std::atoi(env)) : fallback;
}

Vec3 position_of(const CalibrationResult& r, int i) {
  const CalibratedAnchor* a = r.find(std::to_string(i));
  if (a == nullptr) throw std::runtime_error("no anchor " + std::to_string(i));
  return a->position;
}

std::pair<int, int> pair_key(const InterAnchorRange& r) {
  const int a = std::stoi(r.a), b = std::stoi(r.b);
  return {std::min(a, b), std::max(a, b)};
}

// The pairs (i < j) whose every range is flagged.
std::set<std::pair<int, int>> flagged_pairs(const std::vector<InterAnchorRange>& ranges,
                                            const CalibrationResult& r) {
  std::set<std::pair<int, int>> all, kept;
  for (size_t k = 0; k < ranges.size(); ++k) {
    const auto key = pair_key(ranges[k]);
    all.insert(key);
    if (!r.ranges[k].flagged) kept.insert(key);
  }
  std::set<std::pair<int, int>> out;
  for (const auto& p : all)
    if (!kept.count(p)) out.insert(p);
  return out;
}

// Largest anchor distance between a layout and a result after a rigid fit, reflection allowed: ranges
// cannot tell a layout from its mirror image, and the free gauge's rule (Σ z >= 0) picks either side
// when the anchors' heights balance about the gauge plane.
double shape_distance(const std::vector<CalibratedAnchor>& layout, const CalibrationResult& r) {
  std::vector<std::array<double, 3>> a, b;
  for (const CalibratedAnchor& c : layout) {
    const Vec3 q = r.find(c.id)->position;
    a.push_back({c.position.x(), c.position.y(), c.position.z()});
    b.push_back({q.x(), q.y(), q.z()});
  }
  return detail::layout_difference(a, b, 0.03);
}

bool any_range_flagged(const CalibrationResult& r) {
  return std::any_of(r.ranges.begin(), r.ranges.end(), [](const RangeCheck& c) { return c.flagged; });
}

// Draws `count` distinct pairs (i < j) of n anchors, none in `avoid`.
std::vector<std::pair<int, int>> draw_pairs(int n, int count, std::mt19937_64& rng,
                                            const std::vector<std::pair<int, int>>& avoid = {}) {
  std::vector<std::pair<int, int>> all;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (std::find(avoid.begin(), avoid.end(), std::pair{i, j}) == avoid.end()) all.emplace_back(i, j);
  std::shuffle(all.begin(), all.end(), rng);
  all.resize(static_cast<size_t>(count));
  return all;
}

// The case: 8 anchors in an 8 × 8 × 3 m room, every pair measured 5 times with σ = 5 cm, one pair
// missing, two pairs 0.5 m long. Per draw: the free-gauge answer against the oracle (the same fit given
// the input without the two blocked pairs), the flags against the blocked pairs, the σ against the truth.
TEST(LayoutSearch, BlockedPairsMonteCarloMatchesTheOracleAndFlagsExactlyThem) {
  const auto truth = eight_anchors();
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  const char* seed = std::getenv("RTLS_CALIB_SEED");  // another campaign of draws, for the docs
  std::mt19937_64 rng(seed ? std::strtoull(seed, nullptr, 10) : 20261218);
  const int trials = trials_or(60);
  int near_oracle = 0, offered = 0, confident_wrong = 0, exact_flags = 0, coords = 0, inside = 0,
      ambiguous = 0;
  double worst = 0;
  for (int t = 0; t < trials; ++t) {
    const auto missing = draw_pairs(8, 1, rng);
    const auto blocked = draw_pairs(8, 2, rng, missing);
    std::vector<test::PairBias> bias;
    for (const auto& [i, j] : blocked) bias.push_back({i, j, 0.5});
    const auto ranges = survey(truth, 0.05, rng, missing, bias, 5);
    std::vector<InterAnchorRange> clean;
    for (const auto& r : ranges) {
      const auto key = pair_key(r);
      if (std::find(blocked.begin(), blocked.end(), key) == blocked.end()) clean.push_back(r);
    }
    CalibrationOptions o = test::gauge012();
    o.search = std::getenv("RTLS_CALIB_NO_SEARCH") == nullptr;  // the figure without the search, for the docs
    const CalibrationResult r = calibrate_anchors(ranges, o);
    // The best possible answer: least squares on the ranges that are not blocked, none left out.
    CalibrationOptions knows = test::gauge012();
    knows.outlier_threshold = 1e6;
    const CalibrationResult oracle = calibrate_anchors(clean, knows);
    ASSERT_TRUE(r.ok) << r.message;
    ASSERT_TRUE(oracle.ok) << oracle.message;
    const double off = shape_distance(r.anchors, oracle);
    worst = std::max(worst, off);
    near_oracle += off < 0.03;
    // Not the oracle's layout: then it must be offered as an alternative and the result say ambiguous.
    bool among = false;
    for (const AlternativeLayout& alt : r.alternatives)
      among = among || shape_distance(alt.anchors, oracle) < 0.03;
    offered += off < 0.03 || (r.ambiguous && among);
    confident_wrong += off >= 0.03 && !r.ambiguous;
    const auto flags = flagged_pairs(ranges, r);
    exact_flags += flags == std::set<std::pair<int, int>>(blocked.begin(), blocked.end());
    ambiguous += r.ambiguous;
    for (int i = 0; i < 8; ++i)
      for (int k = 0; k < 3; ++k) {
        const double s = std::sqrt(r.find(std::to_string(i))->cov(k, k));
        if (s == 0) continue;  // held by the gauge
        ++coords;
        inside += std::abs(position_of(r, i)[k] - expected[static_cast<size_t>(i)][k]) <= 3 * s;
      }
  }
  const double coverage = static_cast<double>(inside) / coords;
  std::printf(
      "within 3 cm of the oracle %d/%d (worst %.3f m); returned or offered as an ambiguous "
      "alternative %d/%d; confidently wrong %d; exactly the blocked pairs flagged %d/%d; 3σ coverage "
      "%.4f; ambiguous %d\n",
      near_oracle, trials, worst, offered, trials, confident_wrong, exact_flags, trials, coverage, ambiguous);
  RecordProperty("near_oracle", near_oracle);
  RecordProperty("offered", offered);
  RecordProperty("exact_flags", exact_flags);
  // Bounds from four campaigns of 200 draws (RTLS_CALIB_SEED 1-3 and the default; docs/calibration.md):
  // 86-94 % near the oracle, 94-96 % returned or offered, 1.5-3 % confidently wrong, coverage 0.98-0.99.
  EXPECT_GE(near_oracle, static_cast<int>(0.8 * trials));
  EXPECT_GE(offered, static_cast<int>(0.9 * trials));
  EXPECT_LE(confident_wrong, trials / 20);
  EXPECT_GE(exact_flags, static_cast<int>(0.8 * trials));
  EXPECT_GE(coverage, 0.975);
}

// Clean data: nothing flagged, no ambiguity, and the σ covers the error as a Gaussian's would.
TEST(LayoutSearch, CleanDataFlagsNothingAndIsCovered) {
  const auto truth = eight_anchors();
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  std::mt19937_64 rng(7);
  const int trials = trials_or(30);
  int coords = 0, inside = 0, flagged = 0, ambiguous = 0;
  for (int t = 0; t < trials; ++t) {
    const auto ranges = survey(truth, 0.05, rng, draw_pairs(8, 1, rng), {}, 5);
    const CalibrationResult r = calibrate_anchors(ranges, test::gauge012());
    ASSERT_TRUE(r.ok) << r.message;
    flagged += any_range_flagged(r);
    ambiguous += r.ambiguous;
    for (int i = 0; i < 8; ++i)
      for (int k = 0; k < 3; ++k) {
        const double s = std::sqrt(r.find(std::to_string(i))->cov(k, k));
        if (s == 0) continue;
        ++coords;
        inside += std::abs(position_of(r, i)[k] - expected[static_cast<size_t>(i)][k]) <= 2.576 * s;
      }
  }
  const double coverage = static_cast<double>(inside) / coords;
  std::printf("clean: 99%% coverage %.4f, draws with a flag %d/%d, ambiguous %d\n", coverage, flagged, trials,
              ambiguous);
  EXPECT_GE(coverage, 0.97);
  EXPECT_LE(flagged, trials / 10);  // data snooping at 3.5σ flags a clean range now and then
  // A clean draw now and then admits "that pair is blocked and this anchor 15 cm away" nearly as well.
  EXPECT_LE(ambiguous, trials / 20);
}

// Noise-free, rigid: two blocked pairs are found and flagged exactly, every anchor exact.
TEST(LayoutSearch, RigidFrameworkWithTwoBlockedPairsRecoversExactly) {
  const auto truth = eight_anchors();
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  std::mt19937_64 rng(1);
  const std::vector<std::pair<int, int>> blocked = {{0, 5}, {3, 6}};
  const auto ranges = survey(truth, 0.0, rng, {{2, 7}}, {{0, 5, 0.5}, {3, 6, 0.5}}, 1);
  std::vector<InterAnchorRange> sized = ranges;
  for (auto& r : sized) r.sigma = 0.05;
  const CalibrationResult r = calibrate_anchors(sized, test::gauge012());
  ASSERT_TRUE(r.ok) << r.message;
  const std::set<std::pair<int, int>> want(blocked.begin(), blocked.end());
  EXPECT_EQ(flagged_pairs(sized, r), want);
  EXPECT_FALSE(r.ambiguous);
  for (int i = 0; i < 8; ++i)
    EXPECT_LT((position_of(r, i) - expected[static_cast<size_t>(i)]).norm(), 1e-6) << i;
}

// Anchor 7 measured to three anchors only: it may stand on either side of their plane. Both layouts fit
// exactly; the result says so, names the anchor, and its σ covers the other answer.
TEST(LayoutSearch, FlexibleFrameworkIsReportedAsAmbiguous) {
  const auto truth = eight_anchors();
  std::mt19937_64 rng(3);
  std::vector<std::pair<int, int>> missing;
  for (int j = 0; j < 7; ++j)
    if (j != 1 && j != 4 && j != 5) missing.emplace_back(j, 7);
  auto ranges = survey(truth, 0.0, rng, missing, {}, 1);
  for (auto& r : ranges) r.sigma = 0.02;
  const CalibrationResult r = calibrate_anchors(ranges, test::gauge012());
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_TRUE(r.ambiguous);
  ASSERT_EQ(r.alternatives.size(), 1u);
  const AlternativeLayout& alt = r.alternatives.front();
  EXPECT_EQ(alt.moved, std::vector<std::string>({"7"}));
  EXPECT_LT(alt.score_difference, 1e-6);
  // The two answers: anchor 7 and its mirror image through the plane of anchors 1, 4 and 5.
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  const Vec3 n = (expected[4] - expected[1]).cross(expected[5] - expected[1]).normalized();
  const Vec3 mirror = expected[7] - 2.0 * (expected[7] - expected[1]).dot(n) * n;
  const Vec3 mine = position_of(r, 7), other = alt.anchors[7].position;
  const bool as_truth = (mine - expected[7]).norm() < 1e-5 && (other - mirror).norm() < 1e-5;
  const bool as_mirror = (mine - mirror).norm() < 1e-5 && (other - expected[7]).norm() < 1e-5;
  EXPECT_TRUE(as_truth || as_mirror) << mine.transpose() << " / " << other.transpose();
  EXPECT_NEAR(alt.max_shift, (mirror - expected[7]).norm(), 1e-5);
  // Its σ covers the other answer; the anchors that do not move keep the σ of the ranges.
  EXPECT_GE(std::sqrt(r.find("7")->cov.trace()), (other - mine).norm());
  EXPECT_LT(std::sqrt(r.find("6")->cov.trace()), 0.2);
}

}  // namespace
}  // namespace rtls::calib
