// Trilateration: positioning-algorithms.md §2 and RC-3 (canonical frame, rotated frames, both roots,
// the fourth anchor picking the root, Z² < 0 without NaN).
#include "rtls/solve/trilateration.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "rtls/solve/solvers.hpp"
#include "solve/closed_form_scenarios.hpp"

namespace rtls {
namespace {

using test::cf::make_anchors;
using test::cf::ranges_to;

/// Equations (4.1)/(4.2) of the canonical frame A1 = 0, A2 = (U, 0, 0), A3 = (Vx, Vy, 0).
Vec3 canonical(double u, double vx, double vy, double d1, double d2, double d3) {
  const double x = (d1 * d1 - d2 * d2 + u * u) / (2.0 * u);
  const double y = (d1 * d1 - d3 * d3 + vx * vx + vy * vy - 2.0 * x * vx) / (2.0 * vy);
  return {x, y, std::sqrt(d1 * d1 - x * x - y * y)};
}

TEST(Trilateration, CanonicalFrameMatchesTheFormula) {
  const double u = 5.77, vx = 5.55, vy = 5.69;
  const Vec3 a1(0, 0, 0), a2(u, 0, 0), a3(vx, vy, 0);
  const Vec3 tag(1.9, 2.6, -1.95);
  const double d1 = tag.norm(), d2 = (tag - a2).norm(), d3 = (tag - a3).norm();
  const Vec3 c = canonical(u, vx, vy, d1, d2, d3);
  const TrilaterationRoots roots = trilaterate(a1, a2, a3, d1, d2, d3);
  ASSERT_EQ(roots.status, SolveStatus::kOk);
  EXPECT_LT((roots.above - c).norm(), 1e-12);
  EXPECT_LT((roots.below - Vec3(c.x(), c.y(), -c.z())).norm(), 1e-12);
  EXPECT_LT((roots.ez - Vec3::UnitZ()).norm(), 1e-15);
  EXPECT_FALSE(roots.clamped);
}

TEST(Trilateration, RotatedAndTranslatedFramesEqualTheCanonicalFormula) {  // RC-3
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-20.0, 20.0);
  std::uniform_real_distribution<double> pos(0.5, 8.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double u = pos(rng), vx = pos(rng) - 4.0, vy = pos(rng);
    const Vec3 tag(pos(rng) - 2.0, pos(rng) - 2.0, pos(rng) - 4.0);
    const Vec3 a2(u, 0, 0), a3(vx, vy, 0);
    const double d1 = tag.norm(), d2 = (tag - a2).norm(), d3 = (tag - a3).norm();
    const Vec3 c = canonical(u, vx, vy, d1, d2, d3);
    const Mat3 rot = test::cf::random_rotation(rng);
    const Vec3 shift(uni(rng), uni(rng), uni(rng));
    const TrilaterationRoots roots = trilaterate(shift, rot * a2 + shift, rot * a3 + shift, d1, d2, d3);
    ASSERT_EQ(roots.status, SolveStatus::kOk);
    EXPECT_LT((roots.above - (rot * c + shift)).norm(), 1e-9);
    EXPECT_LT((roots.below - (rot * Vec3(c.x(), c.y(), -c.z()) + shift)).norm(), 1e-9);
    const Vec3 truth = rot * tag + shift;
    EXPECT_LT(std::min((roots.above - truth).norm(), (roots.below - truth).norm()), 1e-9);
  }
}

TEST(Trilateration, ThreeRangesReturnBothRootsAndPickTheLowerOne) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {2, 5, 3}});
  const Vec3 tag(2.5, 1.5, 1.2);
  const auto r = ranges_to(anchors, tag);
  const SolveResult res = solve_trilateration(anchors, test::cf::view(r), SolveOptions{});
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_LT((res.p - tag).norm(), 1e-9);
  EXPECT_TRUE(res.flags & fix_flag::kAmbiguous);
  EXPECT_LT((res.alternative - Vec3(2.5, 1.5, 4.8)).norm(), 1e-9);
  EXPECT_EQ(res.used, 0b111u);
  EXPECT_EQ(res.dof, 0);
  EXPECT_TRUE(res.cov.allFinite());
}

TEST(Trilateration, PriorPicksTheNearerRoot) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {2, 5, 3}});
  const Vec3 tag(2.5, 1.5, 4.8);  // above the anchors (e.g. anchors on the floor of a mezzanine)
  SolveOptions o;
  o.prior = Vec3(2, 2, 5);
  const SolveResult res = solve_trilateration(anchors, test::cf::view(ranges_to(anchors, tag)), o);
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_LT((res.p - tag).norm(), 1e-9);
  EXPECT_TRUE(res.flags & fix_flag::kAmbiguous);
  EXPECT_NEAR(res.alternative.z(), 1.2, 1e-9);
}

TEST(Trilateration, FourthAnchorOffThePlanePicksTheRoot) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {2, 5, 3}, {5, 5, 0.5}});
  for (const Vec3& tag : {Vec3(2.5, 1.5, 1.2), Vec3(2.5, 1.5, 4.8)}) {
    const SolveResult res =
        solve_trilateration(anchors, test::cf::view(ranges_to(anchors, tag)), SolveOptions{});
    ASSERT_TRUE(res.ok()) << res.message;
    EXPECT_LT((res.p - tag).norm(), 1e-9);
    EXPECT_FALSE(res.flags & fix_flag::kAmbiguous);
    EXPECT_EQ(res.used, 0b1111u);
    EXPECT_EQ(res.dof, 1);
  }
}

TEST(Trilateration, FourthAnchorInThePlaneCannotDecide) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {2, 5, 3}, {5, 5, 3}});
  const Vec3 tag(2.5, 1.5, 1.2);
  const SolveResult res =
      solve_trilateration(anchors, test::cf::view(ranges_to(anchors, tag)), SolveOptions{});
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_TRUE(res.flags & fix_flag::kAmbiguous);
  EXPECT_LT((res.p - tag).norm(), 1e-9);  // the lower root
  EXPECT_EQ(res.used, 0b111u);
}

TEST(Trilateration, NegativeZSquaredIsClampedWithoutNan) {
  // A tag in the anchors' plane with a short first range: the spheres do not meet (Z² < 0).
  const Vec3 a1(0, 0, 3), a2(6, 0, 3), a3(2, 5, 3);
  const Vec3 tag(2.5, 1.5, 3.0);
  const double d1 = (tag - a1).norm() - 0.2, d2 = (tag - a2).norm(), d3 = (tag - a3).norm();
  const TrilaterationRoots roots = trilaterate(a1, a2, a3, d1, d2, d3);
  ASSERT_EQ(roots.status, SolveStatus::kOk);
  EXPECT_TRUE(roots.clamped);
  EXPECT_EQ(roots.z, 0.0);
  EXPECT_TRUE(roots.above.allFinite());
  EXPECT_EQ(roots.above, roots.below);
  // With a fourth anchor off the plane the clamped fix is a regular (flagged) result.
  const AnchorSet anchors = make_anchors({a1, a2, a3, {5, 5, 0.5}});
  auto r = ranges_to(anchors, tag);
  r[0].range = d1;
  const SolveResult res = solve_trilateration(anchors, test::cf::view(r), SolveOptions{});
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_TRUE(res.flags & fix_flag::kClamped);
  EXPECT_FALSE(res.flags & fix_flag::kAmbiguous);
  EXPECT_TRUE(res.p.allFinite());
  EXPECT_LT((res.p - tag).norm(), 0.5);
}

TEST(Trilateration, ConcentricAndCollinearAnchorsAreRejected) {
  const AnchorSet concentric = make_anchors({{0, 0, 3}, {0, 0, 3.0005}, {2, 5, 3}});
  const Vec3 tag(1, 1, 1);
  SolveResult res =
      solve_trilateration(concentric, test::cf::view(ranges_to(concentric, tag)), SolveOptions{});
  EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry);
  EXPECT_NE(std::string(res.message).find("1 mm"), std::string::npos);
  const AnchorSet collinear = make_anchors({{0, 0, 3}, {3, 0, 3}, {6, 0, 3}});
  res = solve_trilateration(collinear, test::cf::view(ranges_to(collinear, tag)), SolveOptions{});
  EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_trilateration(collinear, test::cf::view(ranges_to(collinear, tag, {0, 1})), SolveOptions{})
                .status,
            SolveStatus::kTooFewMeasurements);
}

TEST(Trilateration, TwoDimensionalModeIsExactWithAnchorsAtDifferentHeights) {
  const AnchorSet anchors = make_anchors({{0, 0, 2.9}, {6, 0, 2.1}, {2, 5, 2.5}, {6, 6, 0.3}});
  const Vec3 tag(2.5, 1.5, 1.2);
  SolveOptions o;
  o.fixed_height = tag.z();
  const SolveResult res = solve_trilateration(anchors, test::cf::view(ranges_to(anchors, tag)), o);
  ASSERT_TRUE(res.ok()) << res.message;
  EXPECT_LT((res.p - tag).norm(), 1e-9);
  EXPECT_TRUE(res.flags & fix_flag::kFixedHeight);
  EXPECT_FALSE(res.flags & fix_flag::kAmbiguous);
  EXPECT_EQ(res.used, 0b111u);
}

TEST(Trilateration, MonteCarloSpreadMatchesTheThreeRangeCrlb) {
  // Ceiling anchors plus one low anchor that only picks the root. The fix uses three ranges, so its
  // spread is the three-range bound σ·sqrt(tr((JᵀJ)⁻¹)), not the four-range one of result.cov.
  const std::vector<Vec3> positions = {{0, 0, 3}, {6, 0, 3}, {2, 5, 3}, {5, 5, 0.5}};
  const AnchorSet anchors = make_anchors(positions);
  const Vec3 tag(2.5, 1.8, 1.0);
  const double sigma = 0.02;
  const double bound = test::cf::range_crlb({positions[0], positions[1], positions[2]}, tag, sigma);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, sigma);
  const auto exact = ranges_to(anchors, tag);
  auto noisy = exact;
  test::cf::ErrorStats stats;
  int wrong_root = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    for (size_t i = 0; i < noisy.size(); ++i) noisy[i].range = exact[i].range + noise(rng);
    const SolveResult res = solve_trilateration(anchors, test::cf::view(noisy), SolveOptions{});
    ASSERT_TRUE(res.ok()) << res.message;
    ASSERT_TRUE(res.p.allFinite());
    if ((res.p - tag).norm() > 1.0) ++wrong_root;
    stats.add(res.p - tag);
  }
  std::printf("trilateration: RMSE %.4f m, 3-range bound %.4f m (ratio %.3f), bias %.4f m, %d wrong roots\n",
              stats.rmse(), bound, stats.rmse() / bound, stats.bias().norm(), wrong_root);
  EXPECT_EQ(wrong_root, 0);
  EXPECT_NEAR(stats.rmse() / bound, 1.0, 0.1);
}

#if RTLS_CF_NO_MALLOC_CHECK
TEST(Trilateration, DoesNotAllocate) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {2, 5, 3}, {5, 5, 0.5}});
  const auto r = ranges_to(anchors, Vec3(2.5, 1.5, 1.2));
  Eigen::internal::set_is_malloc_allowed(false);
  const SolveResult res = solve_trilateration(anchors, test::cf::view(r), SolveOptions{});
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(res.ok());
}
#endif

}  // namespace
}  // namespace rtls
