#include "rtls/eval/align.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace rtls::eval {
namespace {

std::vector<Vec3> cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), 0.5 * u(rng));
  return pts;
}

TEST(Align, RecoversKnownRotationAndTranslation) {
  const Mat3 r = Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 1.0).normalized()).toRotationMatrix();
  const Vec3 t(1.5, -2.25, 0.75);
  const auto src = cloud(50, 1);
  std::vector<Vec3> dst;
  for (const auto& p : src) dst.push_back(r * p + t);
  const auto fit = fit_rigid(src, dst, AlignMode::k3d);
  ASSERT_TRUE(fit);
  EXPECT_LT((fit->rotation - r).norm(), 1e-9);
  EXPECT_LT((fit->translation - t).norm(), 1e-9);
  EXPECT_NEAR(fit->rotation.determinant(), 1.0, 1e-12);
}

TEST(Align, PlanarPointsGiveAProperRotation) {
  // Coplanar points: the SVD has a zero singular value; the fit must not return a reflection.
  std::vector<Vec3> src;
  for (int i = 0; i < 20; ++i) src.emplace_back(std::cos(0.3 * i) * 3, std::sin(0.5 * i) * 2, 0.0);
  const Mat3 r = Eigen::AngleAxisd(-1.1, Vec3::UnitZ()).toRotationMatrix();
  std::vector<Vec3> dst;
  for (const auto& p : src) dst.push_back(r * p + Vec3(0.1, 0.2, 0.3));
  const auto fit = fit_rigid(src, dst, AlignMode::k3d);
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((fit->rotation - r).norm(), 1e-9);
}

TEST(Align, YawOnlyWithTwoDimensionalPoints) {
  const double yaw = 2.5;
  const Mat3 r = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 t(-3.0, 4.0, 0.0);
  auto src = cloud(30, 2);
  std::vector<Vec3> dst;
  for (auto& p : src) {
    dst.push_back(r * Vec3(p.x(), p.y(), 0.0) + t);
    p.z() = kNaN;  // 2-D estimates
  }
  const auto fit = fit_rigid(src, dst, AlignMode::kYaw);
  ASSERT_TRUE(fit);
  EXPECT_LT((fit->rotation - r).norm(), 1e-9);
  EXPECT_LT((fit->translation - t).norm(), 1e-9);
}

TEST(Align, TooFewPoints) {
  const std::vector<Vec3> two{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_FALSE(fit_rigid(two, two, AlignMode::k3d));
  EXPECT_TRUE(fit_rigid(two, two, AlignMode::kYaw));
  EXPECT_FALSE(fit_rigid(two, std::span<const Vec3>(two).first(1), AlignMode::kYaw));
}

TEST(Align, AlignedReportRemovesAFrameError) {
  // Estimates = truth seen in a rotated, shifted frame, plus small noise.
  const Mat3 r = Eigen::AngleAxisd(0.05, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 t(0.3, -0.2, 0.1);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<MatchedPoint> pts;
  const auto truth = cloud(200, 4);
  for (size_t i = 0; i < truth.size(); ++i) {
    const Vec3 est = r * truth[i] + t + Vec3(noise(rng), noise(rng), noise(rng));
    pts.push_back({static_cast<double>(i), "T", est, truth[i]});
  }
  const EvalReport raw = score(pts, 3);
  const auto aligned = evaluate_aligned(pts, AlignMode::k3d, 3);
  ASSERT_TRUE(aligned);
  EXPECT_GT(raw.pooled.rmse_3d, 0.2);
  EXPECT_NEAR(aligned->report.pooled.rmse_3d, 0.01 * std::sqrt(3.0), 0.003);
  EXPECT_LT((aligned->transform.rotation - r.transpose()).norm(), 0.01);
  EXPECT_EQ(aligned->report.tags.at("T").n, 200);
}

TEST(Align, AlignedTwoDimensionalKeepsUnknownZ) {
  std::vector<MatchedPoint> pts;
  for (int i = 0; i < 10; ++i) {
    const Vec3 truth(i, i * i * 0.1, 0.5);
    pts.push_back({0.0, "", Vec3(truth.x() + 1.0, truth.y(), kNaN), truth});
  }
  const auto aligned = evaluate_aligned(pts, AlignMode::k3d, 2);  // dims 2 → yaw
  ASSERT_TRUE(aligned);
  EXPECT_EQ(aligned->report.dims, 2);
  EXPECT_NEAR(aligned->report.pooled.rmse_2d, 0.0, 1e-9);
  EXPECT_NEAR(aligned->transform.translation.x(), -1.0, 1e-9);
}

}  // namespace
}  // namespace rtls::eval
