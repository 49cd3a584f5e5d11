// Linear multilateration (ls, ls-centred, wls): positioning-algorithms.md §3 and RC-1, RC-2, RC-4; the
// WLS weighting by the covariance of the differenced system.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "rtls/solve/solvers.hpp"
#include "solve/closed_form_scenarios.hpp"

namespace rtls {
namespace {

using test::cf::make_anchors;
using test::cf::ranges_to;

using Solver = SolveResult (*)(const AnchorSet&, const MeasurementView&, const SolveOptions&);
constexpr Solver kSolvers[] = {&solve_ls, &solve_ls_centred, &solve_wls};
constexpr const char* kNames[] = {"ls", "ls-centred", "wls"};

std::vector<Vec3> random_anchors(std::mt19937_64& rng, int n, double height_spread) {
  std::uniform_real_distribution<double> xy(0.0, 10.0);
  std::uniform_real_distribution<double> z(2.0 - height_spread, 2.0 + height_spread);
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) out.emplace_back(xy(rng), xy(rng), z(rng));
  return out;
}

TEST(Multilateration, ExactFor4To8AnchorsIn3D) {  // RC-1
  std::mt19937_64 rng(1);
  for (int n = 4; n <= 8; ++n) {
    for (int trial = 0; trial < 10; ++trial) {
      const AnchorSet anchors = make_anchors(random_anchors(rng, n, 1.5));
      const Vec3 tag(3.3, 6.1, 1.1);
      const auto r = ranges_to(anchors, tag);
      for (size_t s = 0; s < std::size(kSolvers); ++s) {
        const SolveResult res = kSolvers[s](anchors, test::cf::view(r), SolveOptions{});
        ASSERT_TRUE(res.ok()) << kNames[s] << ": " << res.message;
        EXPECT_LT((res.p - tag).norm(), 1e-9) << kNames[s] << " n=" << n;
        EXPECT_EQ(res.used, (uint64_t{1} << n) - 1);
        EXPECT_EQ(res.dof, n - 3);
        EXPECT_EQ(res.iterations, 0);
      }
    }
  }
}

TEST(Multilateration, ExactFor3To8AnchorsIn2D) {  // RC-1, 2D
  std::mt19937_64 rng(2);
  SolveOptions o;
  o.fixed_height = 1.3;
  for (int n = 3; n <= 8; ++n) {
    const AnchorSet anchors = make_anchors(random_anchors(rng, n, 0.8));
    const Vec3 tag(4.2, 5.5, 1.3);
    const auto r = ranges_to(anchors, tag);
    for (size_t s = 0; s < std::size(kSolvers); ++s) {
      const SolveResult res = kSolvers[s](anchors, test::cf::view(r), o);
      ASSERT_TRUE(res.ok()) << kNames[s] << ": " << res.message;
      EXPECT_LT((res.p - tag).norm(), 1e-9) << kNames[s] << " n=" << n;
      EXPECT_TRUE(res.flags & fix_flag::kFixedHeight);
      EXPECT_EQ(res.dof, n - 2);
    }
  }
}

TEST(Multilateration, CoplanarAnchorsAreRejectedIn3D) {  // RC-2
  const AnchorSet anchors = make_anchors(test::cf::citrack_anchors(2.0));
  const auto r = ranges_to(anchors, Vec3(2.9, 2.6, 0.05));
  for (size_t s = 0; s < std::size(kSolvers); ++s) {
    const SolveResult res = kSolvers[s](anchors, test::cf::view(r), SolveOptions{});
    EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry) << kNames[s];
    EXPECT_NE(std::string(res.message).find("--dims 2 --height"), std::string::npos) << res.message;
    EXPECT_FALSE(res.ok());
  }
}

TEST(Multilateration, CollinearAnchorsAreRejectedIn2D) {  // RC-2
  const AnchorSet anchors = make_anchors({{0, 0, 2}, {3, 3, 2}, {6, 6, 2}, {9, 9, 2}});
  SolveOptions o;
  o.fixed_height = 1.0;
  const auto r = ranges_to(anchors, Vec3(2, 5, 1));
  for (size_t s = 0; s < std::size(kSolvers); ++s) {
    const SolveResult res = kSolvers[s](anchors, test::cf::view(r), o);
    EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry) << kNames[s];
    EXPECT_NE(std::string(res.message).find("collinear"), std::string::npos);
  }
}

TEST(Multilateration, CollinearAnchorsIn3DAreNotCalledCoplanar) {
  // On a line the 2-D mode is degenerate too: the message must not send the user there.
  const AnchorSet line = make_anchors({{0, 0, 2}, {3, 3, 2}, {6, 6, 2}, {9, 9, 2}});
  const auto r = ranges_to(line, Vec3(2, 5, 1));
  const AnchorSet point = make_anchors({{1, 1, 2}, {1, 1, 2}, {1, 1, 2}, {1, 1, 2}});
  const auto p = ranges_to(point, Vec3(2, 5, 1));
  for (size_t s = 0; s < std::size(kSolvers); ++s) {
    const SolveResult res = kSolvers[s](line, test::cf::view(r), SolveOptions{});
    EXPECT_EQ(res.status, SolveStatus::kDegenerateGeometry) << kNames[s];
    const std::string m = res.message;
    EXPECT_NE(m.find("collinear"), std::string::npos) << m;
    EXPECT_EQ(m.find("coplanar"), std::string::npos) << m;
    EXPECT_EQ(m.find("--dims 2"), std::string::npos) << m;
    const std::string pm = kSolvers[s](point, test::cf::view(p), SolveOptions{}).message;
    EXPECT_NE(pm.find("all at one position"), std::string::npos) << pm;
  }
}

TEST(Multilateration, TooFewRangesAndWrongKinds) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 2}, {2, 5, 3}, {5, 5, 0.5}});
  const Vec3 tag(1, 2, 1);
  const auto three = ranges_to(anchors, tag, {0, 1, 2});
  EXPECT_EQ(solve_ls(anchors, test::cf::view(three), SolveOptions{}).status,
            SolveStatus::kTooFewMeasurements);
  const auto t = test::cf::tdoas_to(anchors, tag);
  EXPECT_EQ(solve_wls(anchors, test::cf::view(t), SolveOptions{}).status, SolveStatus::kUnsupported);
  auto bad = ranges_to(anchors, tag);
  bad[1].anchor = 17;
  EXPECT_EQ(solve_ls(anchors, test::cf::view(bad), SolveOptions{}).status, SolveStatus::kInvalidInput);
}

TEST(Multilateration, HeightOffsetInvarianceIn2D) {  // RC-4
  // Coplanar anchors at h, the tag at h + Δz, solved in 2D at the anchors' height (Δz unknown): the
  // differencing cancels the common Δz² exactly.
  const double h = 2.0;
  const AnchorSet anchors = make_anchors(test::cf::citrack_anchors(h));
  SolveOptions o;
  o.fixed_height = h;
  for (double dz : {-2.07, -1.95, -0.6, 0.5, 2.0}) {
    for (const Vec3& xy : {Vec3(2.9, 2.6, 0), Vec3(0.5, 5.0, 0), Vec3(7.0, -1.0, 0)}) {
      const Vec3 tag(xy.x(), xy.y(), h + dz);
      const auto r = ranges_to(anchors, tag);
      for (size_t s = 0; s < std::size(kSolvers); ++s) {
        const SolveResult res = kSolvers[s](anchors, test::cf::view(r), o);
        ASSERT_EQ(res.status, SolveStatus::kOk) << kNames[s] << ": " << res.message;
        EXPECT_LT((res.p.head<2>() - tag.head<2>()).norm(), 1e-9) << kNames[s] << " dz=" << dz;
        EXPECT_EQ(res.p.z(), h);
      }
      const SolveResult tri = solve_trilateration(anchors, test::cf::view(r), o);
      ASSERT_TRUE(tri.ok()) << tri.message;
      EXPECT_LT((tri.p.head<2>() - tag.head<2>()).norm(), 1e-9) << "trilateration dz=" << dz;
    }
  }
}

TEST(Multilateration, HorizontalRangeClampIsFlagged) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 3}, {6, 6, 3}, {0, 6, 0.2}});
  const Vec3 tag(0.1, 5.9, 0.3);
  SolveOptions o;
  o.fixed_height = 3.0;  // wrong height: the range to the low anchor is shorter than |H − z|
  const SolveResult res = solve_ls(anchors, test::cf::view(ranges_to(anchors, tag)), o);
  EXPECT_TRUE(res.flags & fix_flag::kClamped);
  EXPECT_TRUE(res.p.allFinite());
}

TEST(Multilateration, WlsDoesNotDependOnTheReferenceRangeButLsDoes) {
  std::mt19937_64 rng(5);
  const AnchorSet anchors = make_anchors(random_anchors(rng, 6, 1.5));
  const Vec3 tag(5, 5, 1);
  auto r = ranges_to(anchors, tag);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (auto& x : r) x.range += noise(rng);
  auto rotated = r;
  std::rotate(rotated.begin(), rotated.begin() + 2, rotated.end());
  const SolveOptions o;
  const SolveResult w1 = solve_wls(anchors, test::cf::view(r), o);
  const SolveResult w2 = solve_wls(anchors, test::cf::view(rotated), o);
  EXPECT_LT((w1.p - w2.p).norm(), 1e-9);
  const SolveResult l1 = solve_ls(anchors, test::cf::view(r), o);
  const SolveResult l2 = solve_ls(anchors, test::cf::view(rotated), o);
  EXPECT_GT((l1.p - l2.p).norm(), 1e-6);
  const SolveResult c1 = solve_ls_centred(anchors, test::cf::view(r), o);
  const SolveResult c2 = solve_ls_centred(anchors, test::cf::view(rotated), o);
  EXPECT_LT((c1.p - c2.p).norm(), 1e-9);  // the centred form has no reference either
}

TEST(Multilateration, MonteCarloWlsBeatsLsWithUnequalSigmas) {
  // Six anchors; the first (the LS reference) and one more are noisy. WLS weights by the covariance of
  // the differenced rows and must not be worse than OLS.
  const std::vector<Vec3> positions = {{0, 0, 3.0}, {10, 0, 2.5}, {10, 8, 3.0},
                                       {0, 8, 2.4}, {5, 4, 0.3},  {2, 6, 1.0}};
  const AnchorSet anchors = make_anchors(positions);
  const double sigmas[] = {0.30, 0.03, 0.02, 0.25, 0.03, 0.05};
  const Vec3 tag(4.0, 3.0, 1.2);
  auto exact = ranges_to(anchors, tag);
  for (size_t i = 0; i < exact.size(); ++i) exact[i].sigma = sigmas[i];
  auto noisy = exact;
  std::mt19937_64 rng(99);
  std::normal_distribution<double> n01(0.0, 1.0);
  test::cf::ErrorStats stats[3];
  for (int trial = 0; trial < 2000; ++trial) {
    for (size_t i = 0; i < noisy.size(); ++i) noisy[i].range = exact[i].range + sigmas[i] * n01(rng);
    for (size_t s = 0; s < std::size(kSolvers); ++s) {
      const SolveResult res = kSolvers[s](anchors, test::cf::view(noisy), SolveOptions{});
      ASSERT_TRUE(res.ok()) << res.message;
      stats[s].add(res.p - tag);
    }
  }
  // Reference: the covariance of the GLS estimate of the differenced linear model at the truth,
  // (Aᵀ C_b⁻¹ A)⁻¹. It is above the range CRLB because differencing gives up the ‖p‖² constraint (with
  // four good anchors out of six that costs a factor ≈ 2 here); WLS must reach it, OLS does not.
  const int n = static_cast<int>(positions.size());
  Eigen::MatrixXd a(n - 1, 3);
  Eigen::MatrixXd cb = Eigen::MatrixXd::Constant(n - 1, n - 1, std::pow(exact[0].range * sigmas[0], 2));
  for (int i = 1; i < n; ++i) {
    a.row(i - 1) = (positions[static_cast<size_t>(i)] - positions[0]).transpose();
    cb(i - 1, i - 1) += std::pow(exact[static_cast<size_t>(i)].range * sigmas[i], 2);
  }
  const Mat3 info = a.transpose() * cb.ldlt().solve(a);
  const double gls = std::sqrt(info.inverse().trace());
  Mat3 f = Mat3::Zero();
  for (size_t i = 0; i < positions.size(); ++i) {
    const Vec3 u = (tag - positions[i]).normalized();
    f += u * u.transpose() / (sigmas[i] * sigmas[i]);
  }
  const double crlb = std::sqrt(f.inverse().trace());
  std::printf(
      "unequal sigmas: RMSE ls %.4f, ls-centred %.4f, wls %.4f m; linear-model GLS bound %.4f m, CRLB %.4f "
      "m\n",
      stats[0].rmse(), stats[1].rmse(), stats[2].rmse(), gls, crlb);
  EXPECT_LE(stats[2].rmse(), stats[0].rmse());
  EXPECT_LE(stats[2].rmse(), stats[1].rmse());
  EXPECT_NEAR(stats[2].rmse() / gls, 1.0, 0.1);
}

TEST(Multilateration, MonteCarloEqualSigmasNearTheCrlb) {
  const std::vector<Vec3> positions = {{0, 0, 3.0}, {10, 0, 2.5}, {10, 8, 3.0}, {0, 8, 2.4}, {5, 4, 0.3}};
  const AnchorSet anchors = make_anchors(positions);
  const Vec3 tag(4.0, 3.0, 1.2);
  const double sigma = 0.05;
  const double crlb = test::cf::range_crlb(positions, tag, sigma);
  const auto exact = ranges_to(anchors, tag);
  auto noisy = exact;
  std::mt19937_64 rng(123);
  std::normal_distribution<double> noise(0.0, sigma);
  test::cf::ErrorStats stats[3];
  for (int trial = 0; trial < 2000; ++trial) {
    for (size_t i = 0; i < noisy.size(); ++i) noisy[i].range = exact[i].range + noise(rng);
    for (size_t s = 0; s < std::size(kSolvers); ++s) {
      const SolveResult res = kSolvers[s](anchors, test::cf::view(noisy), SolveOptions{});
      ASSERT_TRUE(res.ok()) << res.message;
      stats[s].add(res.p - tag);
    }
  }
  std::printf("equal sigmas: RMSE ls %.4f, ls-centred %.4f, wls %.4f m; CRLB %.4f m\n", stats[0].rmse(),
              stats[1].rmse(), stats[2].rmse(), crlb);
  for (size_t s = 0; s < std::size(kSolvers); ++s) {
    EXPECT_GT(stats[s].rmse(), 0.95 * crlb) << kNames[s];
    EXPECT_LT(stats[s].rmse(), 2.0 * crlb) << kNames[s];
  }
  EXPECT_LT(stats[2].rmse(), 1.15 * crlb);
}

TEST(ClosedFormContract, EmptyAndNonFiniteInputsGiveAStatusNotAThrow) {
  const AnchorSet anchors = make_anchors({{0, 0, 3}, {6, 0, 2}, {2, 5, 3}, {5, 5, 0.5}, {1, 1, 1}});
  const Solver all[] = {&solve_trilateration, &solve_ls,          &solve_ls_centred,   &solve_wls,
                        &solve_chan,          &solve_tdoa_closed, &solve_aoa_midpoint, &solve_aoa_ls};
  const Vec3 tag(2, 2, 1);
  auto r = ranges_to(anchors, tag);
  r[1].range = kNaN;
  auto t = test::cf::tdoas_to(anchors, tag);
  t[0].ddiff = std::numeric_limits<double>::infinity();
  auto a = test::cf::aoas_to(anchors, tag, {0, 1});
  a[1].elevation = -0.1;
  for (Solver s : all) {
    const SolveResult empty = s(anchors, MeasurementView{}, SolveOptions{});
    EXPECT_EQ(empty.status, SolveStatus::kTooFewMeasurements);
    EXPECT_STRNE(empty.message, "");
    EXPECT_EQ(s(anchors, test::cf::view(r), SolveOptions{}).status, SolveStatus::kInvalidInput);
    EXPECT_EQ(s(anchors, test::cf::view(t), SolveOptions{}).status, SolveStatus::kInvalidInput);
    EXPECT_EQ(s(anchors, test::cf::view(a), SolveOptions{}).status, SolveStatus::kInvalidInput);
  }
}

#if RTLS_CF_NO_MALLOC_CHECK
TEST(Multilateration, DoesNotAllocate) {
  std::mt19937_64 rng(1);
  const AnchorSet anchors = make_anchors(random_anchors(rng, 8, 1.5));
  const auto r = ranges_to(anchors, Vec3(3, 4, 1));
  Eigen::internal::set_is_malloc_allowed(false);
  bool ok = true;
  for (Solver s : kSolvers) ok = ok && s(anchors, test::cf::view(r), SolveOptions{}).ok();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(ok);
}
#endif

}  // namespace
}  // namespace rtls
