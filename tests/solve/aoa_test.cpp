// AoA closed forms: the two-ray midpoint and the N-ray least squares (aoa-uncertainty.md §2, AC-1..AC-5),
// and a Monte Carlo at the lecture-hall sensor layout (Table 1, physical experiment) with 0.45° noise.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "rtls/models/aoa_model.hpp"
#include "rtls/solve/aoa_rays.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"
#include "solve/closed_form_scenarios.hpp"

namespace rtls {
namespace {

using test::cf::aoas_to;
using test::cf::make_anchors;

const Vec3 kCalibration(5.6, 4.0, 1.0);

TEST(AoaMidpoint, DirectionVectorsAndAnglesOfTheSimulatedRoom) {  // AC-1
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  const auto a = aoas_to(sensors, kCalibration, {0, 1});
  EXPECT_NEAR(rad2deg(a[0].azimuth), -147.0508, 1e-4);
  EXPECT_NEAR(rad2deg(a[0].elevation), 114.9947, 1e-4);
  EXPECT_NEAR(rad2deg(a[1].azimuth), -32.0054, 1e-4);
  EXPECT_NEAR(rad2deg(a[1].elevation), 114.4316, 1e-4);
  for (const auto& m : a) EXPECT_NEAR(models::aoa_direction(m.azimuth, m.elevation).norm(), 1.0, 1e-15);
}

TEST(AoaMidpoint, NoiseFreeFixIsExact) {  // AC-2
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  const auto a = aoas_to(sensors, kCalibration, {0, 1});
  const aoa::RayMidpoint mid =
      aoa::ray_midpoint(sensors.position(0), models::aoa_direction(a[0].azimuth, a[0].elevation),
                        sensors.position(1), models::aoa_direction(a[1].azimuth, a[1].elevation));
  ASSERT_EQ(mid.status, SolveStatus::kOk);
  EXPECT_LT((mid.p - kCalibration).norm(), 1e-12);
  EXPECT_NEAR(mid.lambda_a, 7.1000, 1e-4);
  EXPECT_NEAR(mid.lambda_b, 7.253275, 1e-6);
  EXPECT_LT(mid.gap, 1e-12);
  const SolveResult r = solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{});
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT((r.p - kCalibration).norm(), 1e-12);
  EXPECT_EQ(r.used, 0b11u);
  EXPECT_EQ(r.dof, 1);
  EXPECT_TRUE(r.cov.allFinite());
}

TEST(AoaMidpoint, PerturbedFixMatchesTheReferenceAndTheLeastSquaresForm) {  // AC-4
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  auto a = aoas_to(sensors, kCalibration, {0, 1});
  const double d = deg2rad(0.45);
  a[0].azimuth += d;
  a[0].elevation -= d;
  a[1].azimuth -= d;
  a[1].elevation += d;
  const Vec3 u = models::aoa_direction(a[0].azimuth, a[0].elevation);
  const Vec3 v = models::aoa_direction(a[1].azimuth, a[1].elevation);
  const aoa::RayMidpoint mid = aoa::ray_midpoint(sensors.position(0), u, sensors.position(1), v);
  ASSERT_EQ(mid.status, SolveStatus::kOk);
  EXPECT_LT((mid.p - Vec3(5.552305, 3.938702, 0.984372)).norm(), 2e-6);
  EXPECT_NEAR(mid.gap, 0.0942, 1e-4);
  EXPECT_NEAR((mid.p - kCalibration).norm(), 0.0792, 1e-4);
  const Vec3 origins[2] = {sensors.position(0), sensors.position(1)};
  const Vec3 dirs[2] = {u, v};
  const double weights[2] = {1.0, 1.0};
  const aoa::RaysFit ls = aoa::rays_least_squares(origins, dirs, weights);
  ASSERT_EQ(ls.status, SolveStatus::kOk);
  EXPECT_LT((ls.p - mid.p).norm(), 1e-9);
}

TEST(AoaMidpoint, EqualsUnweightedLeastSquaresForRandomNoisyPairs) {
  const AnchorSet sensors = make_anchors(test::cf::aoa_lecture_hall_sensors());
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> ux(0.5, 10.5), uy(0.5, 6.5), uz(0.2, 2.5);
  std::normal_distribution<double> noise(0.0, deg2rad(2.0));
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 tag(ux(rng), uy(rng), uz(rng));
    const int b = 1 + trial % 3;
    auto a = aoas_to(sensors, tag, {0, b});
    for (auto& m : a) {
      m.azimuth += noise(rng);
      m.elevation += noise(rng);
    }
    const Vec3 origins[2] = {sensors.position(0), sensors.position(b)};
    const Vec3 dirs[2] = {models::aoa_direction(a[0].azimuth, a[0].elevation),
                          models::aoa_direction(a[1].azimuth, a[1].elevation)};
    const double weights[2] = {1.0, 1.0};
    const aoa::RaysFit ls = aoa::rays_least_squares(origins, dirs, weights);
    const SolveResult mid = solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{});
    ASSERT_TRUE(mid.ok()) << mid.message;
    ASSERT_EQ(ls.status, SolveStatus::kOk);
    EXPECT_LT((ls.p - mid.p).norm(), 1e-9);
  }
}

TEST(AoaLs, NoiseFreeExactWithTwoToFourSensors) {
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  for (const Vec3& tag : {kCalibration, Vec3(0.5, 0.5, 0.5), Vec3(10.5, 7.0, 3.5), Vec3(3.0, 6.0, 2.0)}) {
    for (const std::vector<int>& which : {std::vector<int>{0, 1}, {0, 3}, {0, 1, 2}, {0, 1, 2, 3}}) {
      const auto a = aoas_to(sensors, tag, which);
      const SolveResult r = solve_aoa_ls(sensors, test::cf::view(a), SolveOptions{});
      ASSERT_TRUE(r.ok()) << r.message;
      EXPECT_LT((r.p - tag).norm(), 1e-9);
      EXPECT_EQ(r.used, (uint64_t{1} << which.size()) - 1);
      EXPECT_EQ(r.iterations, 2);
      if (which.size() == 2) {
        const SolveResult mid = solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{});
        ASSERT_TRUE(mid.ok());
        EXPECT_LT((mid.p - r.p).norm(), 1e-9);
      }
    }
  }
}

TEST(AoaLs, TwoDimensionalModeIsExact) {
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  const Vec3 tag(3.0, 2.0, 1.1);
  SolveOptions o;
  o.fixed_height = tag.z();
  const auto a = aoas_to(sensors, tag, {0, 1, 2});
  const SolveResult r = solve_aoa_ls(sensors, test::cf::view(a), o);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT((r.p - tag).norm(), 1e-9);
  EXPECT_TRUE(r.flags & fix_flag::kFixedHeight);
  const auto two = aoas_to(sensors, tag, {0, 1});
  const SolveResult mid = solve_aoa_midpoint(sensors, test::cf::view(two), o);
  ASSERT_TRUE(mid.ok()) << mid.message;
  EXPECT_LT((mid.p - tag).norm(), 1e-9);
}

TEST(AoaMidpoint, ParallelRaysAreRejected) {  // AC-5
  const AnchorSet sensors = make_anchors({{0, 0, 3}, {5, 0, 3}, {0, 4, 3}});
  // Both sensors look along +X, horizontally: parallel rays, and coaxial for the first pair.
  std::vector<AoaMeas> a = {{0, 0.0, kPi / 2, 0.0, 1.0, kNaN}, {1, 0.0, kPi / 2, 0.0, 1.0, kNaN}};
  SolveResult r = solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kDegenerateGeometry);
  EXPECT_NE(std::string(r.message).find("parallel"), std::string::npos);
  a[1].sensor = 2;
  EXPECT_EQ(solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{}).status,
            SolveStatus::kDegenerateGeometry);
  a.push_back({1, 0.0, kPi / 2, 0.0, 1.0, kNaN});
  EXPECT_EQ(solve_aoa_ls(sensors, test::cf::view(a), SolveOptions{}).status,
            SolveStatus::kDegenerateGeometry);
}

TEST(AoaMidpoint, IntersectionBehindASensorIsRejected) {  // AC-5
  const AnchorSet sensors = make_anchors({{0, 0, 3}, {10, 0, 3}});
  const Vec3 tag(5, 2, 1);
  auto a = aoas_to(sensors, tag, {0, 1});
  // Sensor B reports the opposite direction: the lines still meet at the tag, but behind B.
  const Vec3 back = -(tag - sensors.position(1)).normalized();
  a[1].azimuth = std::atan2(back.y(), back.x());
  a[1].elevation = std::acos(back.z());
  const SolveResult r = solve_aoa_midpoint(sensors, test::cf::view(a), SolveOptions{});
  EXPECT_EQ(r.status, SolveStatus::kNoSolution);
  EXPECT_NE(std::string(r.message).find("behind"), std::string::npos);
  EXPECT_EQ(solve_aoa_ls(sensors, test::cf::view(a), SolveOptions{}).status, SolveStatus::kNoSolution);
  const aoa::RayMidpoint mid = aoa::ray_midpoint(
      sensors.position(0), models::aoa_direction(a[0].azimuth, a[0].elevation), sensors.position(1), back);
  EXPECT_LT(mid.lambda_b, 0.0);
}

TEST(AoaMidpoint, WrongCountsAndCoincidentSensors) {
  const AnchorSet sensors = make_anchors({{0, 0, 3}, {10, 0, 3}, {5, 8, 3}, {0, 0, 3.0002}});
  const Vec3 tag(5, 2, 1);
  EXPECT_EQ(solve_aoa_midpoint(sensors, test::cf::view(aoas_to(sensors, tag, {0})), SolveOptions{}).status,
            SolveStatus::kTooFewMeasurements);
  EXPECT_EQ(
      solve_aoa_midpoint(sensors, test::cf::view(aoas_to(sensors, tag, {0, 1, 2})), SolveOptions{}).status,
      SolveStatus::kUnsupported);
  EXPECT_EQ(solve_aoa_midpoint(sensors, test::cf::view(aoas_to(sensors, tag, {0, 3})), SolveOptions{}).status,
            SolveStatus::kDegenerateGeometry);
  EXPECT_EQ(solve_aoa_ls(sensors, test::cf::view(aoas_to(sensors, tag, {0})), SolveOptions{}).status,
            SolveStatus::kTooFewMeasurements);
  const auto ranges = test::cf::ranges_to(sensors, tag);
  EXPECT_EQ(solve_aoa_ls(sensors, test::cf::view(ranges), SolveOptions{}).status, SolveStatus::kUnsupported);
}

TEST(AoaMonteCarlo, LectureHallSpreadAtTheCalibrationPoint) {
  // Physical-experiment sensors (Table 1), 0.45° per-sample SD on each angle (§4.3), tag at the
  // calibration point. The midpoint of pairs AB and AD and aoa-ls over all four sensors must be unbiased
  // and spread like the linearised covariance σ²(JᵀJ)⁻¹ of their own angles.
  const AnchorSet sensors = make_anchors(test::cf::aoa_lecture_hall_sensors());
  const Vec3 tag = test::cf::kLectureHallCalibration;
  const double sigma = deg2rad(0.45);
  SolveOptions o;
  o.noise.aoa_sigma = sigma;
  std::mt19937_64 rng(2017);
  std::normal_distribution<double> noise(0.0, sigma);
  struct Case {
    const char* name;
    std::vector<int> sensors;
    bool midpoint;
  };
  const Case cases[] = {
      {"midpoint AB", {0, 1}, true}, {"midpoint AD", {0, 3}, true}, {"aoa-ls ABCD", {0, 1, 2, 3}, false}};
  for (const Case& c : cases) {
    const auto exact = aoas_to(sensors, tag, c.sensors);
    const SolveResult at_truth = solve_aoa_ls(sensors, test::cf::view(exact), o);
    ASSERT_TRUE(at_truth.ok());
    const double predicted = std::sqrt(at_truth.cov.trace());
    auto noisy = exact;
    test::cf::ErrorStats stats;
    double gap_sum = 0.0;
    for (int trial = 0; trial < 2000; ++trial) {
      for (size_t i = 0; i < noisy.size(); ++i) {
        noisy[i].azimuth = exact[i].azimuth + noise(rng);
        noisy[i].elevation = exact[i].elevation + noise(rng);
      }
      const SolveResult r = c.midpoint ? solve_aoa_midpoint(sensors, test::cf::view(noisy), o)
                                       : solve_aoa_ls(sensors, test::cf::view(noisy), o);
      ASSERT_TRUE(r.ok()) << r.message;
      stats.add(r.p - tag);
      if (c.midpoint) {
        const aoa::RayMidpoint mid = aoa::ray_midpoint(
            sensors.position(c.sensors[0]), models::aoa_direction(noisy[0].azimuth, noisy[0].elevation),
            sensors.position(c.sensors[1]), models::aoa_direction(noisy[1].azimuth, noisy[1].elevation));
        gap_sum += mid.gap;
      }
    }
    std::printf("%s: RMSE %.4f m, predicted %.4f m (ratio %.3f), bias %.4f m, max %.4f m, mean gap %.4f m\n",
                c.name, stats.rmse(), predicted, stats.rmse() / predicted, stats.bias().norm(), stats.max,
                gap_sum / stats.n);
    EXPECT_NEAR(stats.rmse() / predicted, 1.0, 0.1) << c.name;
    EXPECT_LT(stats.bias().norm(), 0.005) << c.name;
    EXPECT_LT(stats.rmse(), 0.15) << c.name;  // centimetres at ≈ 7 m with 0.45°
  }
}

#if RTLS_CF_NO_MALLOC_CHECK
TEST(AoaLs, DoesNotAllocate) {
  const AnchorSet sensors = make_anchors(test::cf::aoa_simulation_sensors());
  const auto a4 = aoas_to(sensors, kCalibration, {0, 1, 2, 3});
  const auto a2 = aoas_to(sensors, kCalibration, {0, 1});
  Eigen::internal::set_is_malloc_allowed(false);
  const bool ok = solve_aoa_ls(sensors, test::cf::view(a4), SolveOptions{}).ok() &&
                  solve_aoa_midpoint(sensors, test::cf::view(a2), SolveOptions{}).ok();
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(ok);
}
#endif

}  // namespace
}  // namespace rtls
