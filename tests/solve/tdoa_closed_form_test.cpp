// Quadratic closed-form TDOA fix: tdoa-wls-crlb-autopositioning.md §3.4, TC-5 and TC-7 on the assumed
// four-anchor fire-rescue geometry (§0.1).
#include "rtls/solve/tdoa_closed_form.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "rtls/solve/solvers.hpp"
#include "solve/closed_form_scenarios.hpp"

namespace rtls {
namespace {

using test::cf::fire_rescue_anchors;
using test::cf::kFireRescuePoints;
using test::cf::make_anchors;
using test::cf::tdoas_to;

tdoa::ClosedForm roots_of(const AnchorSet& anchors, const std::vector<TdoaMeas>& t,
                          const SolveOptions& o = {}) {
  tdoa::ReferencedTdoas sys;
  tdoa::reference_tdoas(anchors, test::cf::view(t), o, o.fixed_height ? 2 : 3, sys);
  EXPECT_EQ(sys.status, SolveStatus::kOk) << sys.message;
  return tdoa::closed_form_roots(sys);
}

TEST(TdoaClosedForm, NoiseFreeExactWithOneAdmissibleRoot) {  // TC-5
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  const double expected_r1[4] = {2.900431, 4.162031, 3.095561, 2.383799};
  for (size_t k = 0; k < kFireRescuePoints.size(); ++k) {
    const Vec3& p = kFireRescuePoints[k];
    const auto t = tdoas_to(anchors, p);
    const tdoa::ClosedForm cf = roots_of(anchors, t);
    ASSERT_EQ(cf.status, SolveStatus::kOk);
    ASSERT_EQ(cf.roots, 2);
    int admissible = 0;
    for (const auto& root : cf.root) {
      if (!root.admissible) continue;
      ++admissible;
      EXPECT_NEAR(root.r1, expected_r1[k], 5e-7);
      EXPECT_LT((root.p - p).norm(), 1e-9);
    }
    EXPECT_EQ(admissible, 1);
    const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(t), SolveOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.p - p).norm(), 1e-9);
    EXPECT_FALSE(r.flags & fix_flag::kAmbiguous);
    EXPECT_EQ(r.used, 0b111u);
    EXPECT_EQ(r.dof, 0);
  }
}

TEST(TdoaClosedForm, MonteCarloRmseNearCrlb) {  // TC-7
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  const double sigma = 0.01;  // per arrival
  SolveOptions o;
  o.noise.tdoa_sigma = sigma * std::sqrt(2.0);
  const double published_crlb[4] = {0.0332, 0.0305, 0.0300, 0.0323};
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  constexpr int kTrials = 4000;
  for (size_t k = 0; k < kFireRescuePoints.size(); ++k) {
    const Vec3& p = kFireRescuePoints[k];
    const double crlb = test::cf::tdoa_crlb(anchors, p, sigma);
    EXPECT_NEAR(crlb, published_crlb[k], 1e-4);
    const auto exact = tdoas_to(anchors, p);
    auto noisy = exact;
    test::cf::ErrorStats stats;
    int failures = 0;
    int ambiguous = 0;
    for (int trial = 0; trial < kTrials; ++trial) {
      const double n_ref = sigma * n01(rng);
      for (size_t i = 0; i < noisy.size(); ++i) noisy[i].ddiff = exact[i].ddiff + sigma * n01(rng) - n_ref;
      const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(noisy), o);
      if (!r.ok()) {
        ++failures;
        continue;
      }
      if (r.flags & fix_flag::kAmbiguous) ++ambiguous;
      stats.add(r.p - p);
    }
    std::printf(
        "tdoa-closed M=4 point %zu: RMSE %.4f m, CRLB %.4f m (ratio %.3f), %d ambiguous, %d failures\n", k,
        stats.rmse(), crlb, stats.rmse() / crlb, ambiguous, failures);
    EXPECT_EQ(failures, 0);
    EXPECT_EQ(ambiguous, 0);
    EXPECT_NEAR(stats.rmse() / crlb, 1.0, 0.05);
  }
}

TEST(TdoaClosedForm, TwoAdmissibleRootsAreFlaggedAndThePriorDecides) {
  // Outside the anchors' footprint both roots of this point are admissible; the spurious one is nearer
  // the anchors' centroid, so only the prior picks the true point.
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  const Vec3 p(-6, -4, 6);
  const auto t = tdoas_to(anchors, p);
  const tdoa::ClosedForm cf = roots_of(anchors, t);
  ASSERT_EQ(cf.roots, 2);
  EXPECT_TRUE(cf.root[0].admissible && cf.root[1].admissible);
  SolveOptions o;
  const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(t), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.flags & fix_flag::kAmbiguous);
  ASSERT_TRUE(r.alternative.allFinite());
  EXPECT_LT(std::min((r.p - p).norm(), (r.alternative - p).norm()), 1e-8);
  o.prior = Vec3(-6.5, -4.5, 6.5);
  const SolveResult with_prior = solve_tdoa_closed(anchors, test::cf::view(t), o);
  ASSERT_TRUE(with_prior.ok());
  EXPECT_LT((with_prior.p - p).norm(), 1e-8);
  EXPECT_TRUE(with_prior.flags & fix_flag::kAmbiguous);
  EXPECT_GT((with_prior.alternative - p).norm(), 0.1);
}

TEST(TdoaClosedForm, InconsistentDifferencesHaveNoAdmissibleRoot) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  auto t = tdoas_to(anchors, kFireRescuePoints[0]);
  for (auto& d : t) d.ddiff = -(anchors.position(d.anchor_b) - anchors.position(d.anchor_a)).norm() - 1.0;
  const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(t), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kNoSolution) << r.message;
}

TEST(TdoaClosedForm, CoplanarAnchorsAreDegenerate) {
  const AnchorSet anchors = make_anchors({{0, 0, 1}, {5, 0, 1}, {5, 5, 1}, {0, 5, 1}});
  const SolveResult r =
      solve_tdoa_closed(anchors, test::cf::view(tdoas_to(anchors, Vec3(2, 2, 0))), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kDegenerateGeometry);
}

TEST(TdoaClosedForm, OverdeterminedSystemUsesEveryDifference) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(true));
  for (const Vec3& p : kFireRescuePoints) {
    const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(tdoas_to(anchors, p)), SolveOptions{});
    ASSERT_TRUE(r.ok()) << r.message;
    EXPECT_LT((r.p - p).norm(), 1e-9);
    EXPECT_EQ(r.used, 0b1111u);
  }
}

TEST(TdoaClosedForm, TwoDimensionalModeWithThreeAnchors) {
  const AnchorSet anchors = make_anchors({{0, 0, 2.5}, {8, 0, 2.0}, {4, 7, 3.0}});
  const Vec3 p(3.3, 2.4, 1.2);
  SolveOptions o;
  o.fixed_height = p.z();
  const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(tdoas_to(anchors, p)), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT((r.p - p).norm(), 1e-9);
  EXPECT_TRUE(r.flags & fix_flag::kFixedHeight);
}

#if RTLS_CF_NO_MALLOC_CHECK
TEST(TdoaClosedForm, DoesNotAllocate) {
  const AnchorSet anchors = make_anchors(fire_rescue_anchors(false));
  const auto t = tdoas_to(anchors, kFireRescuePoints[1]);
  Eigen::internal::set_is_malloc_allowed(false);
  const SolveResult r = solve_tdoa_closed(anchors, test::cf::view(t), SolveOptions{});
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(r.ok());
}
#endif

}  // namespace
}  // namespace rtls
