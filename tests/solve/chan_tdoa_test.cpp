// Chan two-step TDOA WLS: tdoa-wls-crlb-autopositioning.md TC-1, TC-2, TC-4, TC-6, TC-8 on the assumed
// fire-rescue geometry (§0.1) with the extra air anchor A5 = (2, 2, 2.85).
#include "rtls/solve/chan_tdoa.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"
#include "solve/closed_form_scenarios.hpp"

namespace rtls {
namespace {

using test::cf::fire_rescue_anchors;
using test::cf::kFireRescuePoints;
using test::cf::make_anchors;
using test::cf::tdoas_to;

tdoa::ReferencedTdoas referenced(const AnchorSet& anchors, const std::vector<TdoaMeas>& t,
                                 const SolveOptions& o, int min_differences = 3) {
  tdoa::ReferencedTdoas sys;
  tdoa::reference_tdoas(anchors, test::cf::view(t), o, min_differences, sys);
  return sys;
}

TEST(ChanTdoa, LinearisationIdentityHoldsForTheBuiltRows) {  // TC-1
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 7.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const auto t = tdoas_to(anchors, p);
    const tdoa::ReferencedTdoas sys = referenced(anchors, t, SolveOptions{});
    ASSERT_EQ(sys.status, SolveStatus::kOk);
    const double r1 = (p - sys.origin).norm();
    for (int i = 0; i < sys.n; ++i) {
      const double lhs = sys.rel.row(i).dot(p - sys.origin) + sys.d(i) * r1;
      EXPECT_NEAR(lhs, sys.h(i), 1e-12 * std::max(1.0, std::abs(sys.h(i))));
    }
  }
}

TEST(ChanTdoa, StepOneGivesThetaWithPositiveSign) {  // TC-2
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  const auto t = tdoas_to(anchors, kFireRescuePoints[0]);
  const tdoa::ReferencedTdoas sys = referenced(anchors, t, SolveOptions{});
  for (int passes : {1, 2}) {
    const tdoa::ChanStep1 s1 = tdoa::chan_step1(sys, passes);
    ASSERT_EQ(s1.status, SolveStatus::kOk) << s1.message;
    EXPECT_NEAR(s1.theta(0), 1.5, 1e-9);
    EXPECT_NEAR(s1.theta(1), 1.4, 1e-9);
    EXPECT_NEAR(s1.theta(2), 0.8, 1e-9);
    EXPECT_NEAR(s1.theta(3), 2.900431, 5e-7);
  }
}

TEST(ChanTdoa, StepOneRankGuard) {  // TC-4
  const SolveOptions o;
  const AnchorSet four = make_anchors(fire_rescue_anchors(false));
  const tdoa::ChanStep1 s4 = tdoa::chan_step1(referenced(four, tdoas_to(four, kFireRescuePoints[0]), o));
  EXPECT_EQ(s4.status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(s4.rank, 3);
  const AnchorSet five = make_anchors(fire_rescue_anchors(true));
  const tdoa::ChanStep1 s5 = tdoa::chan_step1(referenced(five, tdoas_to(five, kFireRescuePoints[0]), o));
  EXPECT_EQ(s5.status, SolveStatus::kOk);
  EXPECT_EQ(s5.rank, 4);
}

TEST(ChanTdoa, NoiseFreeExactAtTheFourTestPoints) {  // TC-6, noise-free part
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  for (const Vec3& p : kFireRescuePoints) {
    const auto t = tdoas_to(anchors, p);
    const SolveResult r = solve_chan(anchors, test::cf::view(t), SolveOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.p - p).norm(), 1e-9);
    EXPECT_EQ(r.flags & (fix_flag::kFallback | fix_flag::kAmbiguous | fix_flag::kClamped), 0u);
    EXPECT_EQ(r.used, 0b1111u);
    EXPECT_EQ(r.iterations, 3);
    EXPECT_EQ(r.dof, 1);
    EXPECT_TRUE(r.cov.allFinite());
    const tdoa::ChanStep1 s1 = tdoa::chan_step1(referenced(anchors, t, SolveOptions{}));
    EXPECT_LT((s1.theta.head<3>() - p).norm(), 1e-9);
    EXPECT_NEAR(s1.theta(3), (p - anchors.position(0)).norm(), 1e-9);
  }
}

TEST(ChanTdoa, StepTwoExactWithPerfectStepOneAndClampsWithoutNan) {  // TC-8
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  for (const Vec3& p : kFireRescuePoints) {
    const tdoa::ReferencedTdoas sys = referenced(anchors, tdoas_to(anchors, p), SolveOptions{});
    tdoa::ChanStep1 s1 = tdoa::chan_step1(sys);
    ASSERT_EQ(s1.status, SolveStatus::kOk);
    s1.theta.head<3>() = p;
    s1.theta(3) = (p - anchors.position(0)).norm();
    const tdoa::ChanStep2 s2 = tdoa::chan_step2(sys, s1);
    EXPECT_TRUE(s2.ok);
    EXPECT_FALSE(s2.clamped);
    EXPECT_LT((s2.p - p).norm(), 1e-12);
    // An r_1 far too small for the offsets makes squared offsets negative: clamped, finite.
    s1.theta(3) = 0.1;
    const tdoa::ChanStep2 bad = tdoa::chan_step2(sys, s1);
    EXPECT_TRUE(bad.clamped);
    EXPECT_TRUE(bad.p.allFinite());
  }
}

TEST(ChanTdoa, MonteCarloRmseWithinFivePercentOfCrlb) {  // TC-6
  // σ = 1 cm per arrival; the TDOA sigma of one difference is √2 cm and the default correlated noise
  // model turns that into Q = σ²(I + 11ᵀ).
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  const double sigma = 0.01;
  SolveOptions o;
  o.noise.tdoa_sigma = sigma * std::sqrt(2.0);
  const double published_crlb[4] = {0.0166, 0.0171, 0.0146, 0.0145};
  std::mt19937_64 rng(20230611);
  std::normal_distribution<double> n01(0.0, 1.0);
  constexpr int kTrials = 4000;
  for (size_t k = 0; k < kFireRescuePoints.size(); ++k) {
    const Vec3& p = kFireRescuePoints[k];
    const double crlb = test::cf::tdoa_crlb(anchors, p, sigma);
    EXPECT_NEAR(crlb, published_crlb[k], 1e-4);
    const auto exact = tdoas_to(anchors, p);
    std::vector<TdoaMeas> noisy = exact;
    test::cf::ErrorStats stats;
    int failures = 0;
    for (int trial = 0; trial < kTrials; ++trial) {
      const double n_ref = sigma * n01(rng);
      for (size_t i = 0; i < noisy.size(); ++i) noisy[i].ddiff = exact[i].ddiff + sigma * n01(rng) - n_ref;
      const SolveResult r = solve_chan(anchors, test::cf::view(noisy), o);
      if (!r.ok()) {
        ++failures;
        continue;
      }
      stats.add(r.p - p);
    }
    std::printf("chan M=5 point %zu: RMSE %.4f m, CRLB %.4f m (ratio %.3f), bias %.4f m, %d failures\n", k,
                stats.rmse(), crlb, stats.rmse() / crlb, stats.bias().norm(), failures);
    EXPECT_EQ(failures, 0);
    EXPECT_NEAR(stats.rmse() / crlb, 1.0, 0.05);
  }
}

TEST(ChanTdoa, FourAnchorsFallBackToClosedForm) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  for (const Vec3& p : kFireRescuePoints) {
    const SolveResult r = solve_chan(anchors, test::cf::view(tdoas_to(anchors, p)), SolveOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_TRUE(r.flags & fix_flag::kFallback);
    EXPECT_LT((r.p - p).norm(), 1e-9);
  }
}

TEST(ChanTdoa, RejectsDifferencesWithoutOneReference) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  auto t = tdoas_to(anchors, kFireRescuePoints[0]);
  t[2].anchor_a = 1;
  const SolveResult r = solve_chan(anchors, test::cf::view(t), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kUnsupported);
  EXPECT_NE(std::string(r.message).find("one reference anchor"), std::string::npos);
}

TEST(ChanTdoa, RejectsTooFewAndCoplanarAndOtherKinds) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  const auto t = tdoas_to(anchors, kFireRescuePoints[0], 0, {1, 2});
  EXPECT_EQ(solve_chan(anchors, test::cf::view(t), SolveOptions{}).status, SolveStatus::kTooFewMeasurements);
  const auto ranges = test::cf::ranges_to(anchors, kFireRescuePoints[0]);
  EXPECT_EQ(solve_chan(anchors, test::cf::view(ranges), SolveOptions{}).status, SolveStatus::kUnsupported);
  const AnchorSet flat = make_anchors({{0, 0, 1}, {5, 0, 1}, {5, 5, 1}, {0, 5, 1}, {2, 3, 1}});
  const SolveResult r = solve_chan(flat, test::cf::view(tdoas_to(flat, Vec3(2, 2, 0))), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kDegenerateGeometry) << r.message;
}

TEST(ChanTdoa, TwoDimensionalModeWithFourAnchors) {
  const AnchorSet anchors = make_anchors({{0, 0, 2.5}, {8, 0, 2.4}, {8, 6, 2.6}, {0, 6, 2.5}});
  const Vec3 p(3.1, 2.2, 1.1);
  SolveOptions o;
  o.fixed_height = p.z();
  const SolveResult r = solve_chan(anchors, test::cf::view(tdoas_to(anchors, p)), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT((r.p - p).norm(), 1e-9);
  EXPECT_TRUE(r.flags & fix_flag::kFixedHeight);
  EXPECT_FALSE(r.flags & fix_flag::kFallback);
  EXPECT_EQ(r.cov(2, 2), 0.0);
}

TEST(ChanTdoa, IndependentNoiseModelIsExactToo) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  SolveOptions o;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  for (const Vec3& p : kFireRescuePoints) {
    const SolveResult r = solve_chan(anchors, test::cf::view(tdoas_to(anchors, p)), o);
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.p - p).norm(), 1e-9);
  }
}

TEST(ChanTdoa, UsedBitsFollowTheRangesOfTheEpoch) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  const Vec3 p = kFireRescuePoints[1];
  const auto ranges = test::cf::ranges_to(anchors, p, {0, 1});
  const auto t = tdoas_to(anchors, p);
  const SolveResult r = solve_chan(anchors, MeasurementView{ranges, t, {}}, SolveOptions{});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(r.used, uint64_t{0b1111} << 2);
  EXPECT_LT((r.p - p).norm(), 1e-9);
}

#if RTLS_CF_NO_MALLOC_CHECK
TEST(ChanTdoa, DoesNotAllocate) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  const auto t = tdoas_to(anchors, kFireRescuePoints[2]);
  Eigen::internal::set_is_malloc_allowed(false);
  const SolveResult r = solve_chan(anchors, test::cf::view(t), SolveOptions{});
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(r.ok());
}
#endif

}  // namespace
}  // namespace rtls
