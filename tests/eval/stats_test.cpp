#include "rtls/eval/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rtls::eval {
namespace {

TEST(Stats, EmptyIsNaN) {
  const ErrorStats s = error_stats({});
  EXPECT_EQ(s.n, 0);
  EXPECT_TRUE(std::isnan(s.rmse_3d));
  EXPECT_TRUE(std::isnan(s.median_3d));
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
}

TEST(Stats, ConstantOffset) {
  const std::vector<Vec3> e(10, Vec3(0.3, 0.4, 0.0));
  const ErrorStats s = error_stats(e);
  EXPECT_EQ(s.n, 10);
  EXPECT_DOUBLE_EQ(s.rmse_2d, 0.5);
  EXPECT_DOUBLE_EQ(s.rmse_3d, 0.5);
  EXPECT_DOUBLE_EQ(s.mean_3d, 0.5);
  EXPECT_DOUBLE_EQ(s.median_3d, 0.5);
  EXPECT_DOUBLE_EQ(s.p95_3d, 0.5);
  EXPECT_DOUBLE_EQ(s.max_3d, 0.5);
  EXPECT_NEAR(s.mrse, 0.0, 1e-15);  // no spread about the mean: pure bias
}

TEST(Stats, PercentilesInterpolateBetweenOrderStatistics) {
  std::vector<Vec3> e;
  for (int k : {7, 3, 10, 1, 5, 2, 9, 4, 8, 6}) e.emplace_back(0.0, 0.0, k);  // 1..10, unsorted
  const ErrorStats s = error_stats(e);
  EXPECT_DOUBLE_EQ(s.median_3d, 5.5);
  EXPECT_DOUBLE_EQ(s.p90_3d, 9.1);   // h = 0.9·9 = 8.1
  EXPECT_DOUBLE_EQ(s.p95_3d, 9.55);  // h = 8.55
  EXPECT_DOUBLE_EQ(s.mean_3d, 5.5);
  EXPECT_DOUBLE_EQ(s.max_3d, 10.0);
  EXPECT_DOUBLE_EQ(s.rmse_3d, std::sqrt(38.5));  // Σk² / 10 = 385 / 10
  EXPECT_DOUBLE_EQ(s.rmse_2d, 0.0);
  EXPECT_DOUBLE_EQ(s.mrse, std::sqrt(8.25));  // population variance of 1..10
}

TEST(Stats, PercentileEdges) {
  const std::vector<double> v{1.0, 2.0, 4.0};
  EXPECT_EQ(percentile(v, 0.0), 1.0);
  EXPECT_EQ(percentile(v, 1.0), 4.0);
  EXPECT_EQ(percentile(v, 0.75), 3.0);
  EXPECT_EQ(percentile(v, 2.0), 4.0);  // clamped
  const std::vector<double> one{7.0};
  EXPECT_EQ(percentile(one, 0.9), 7.0);
}

TEST(Stats, MrseIsSpreadAboutTheMean) {
  const std::vector<Vec3> e{Vec3(1, 0, 0), Vec3(3, 0, 0), Vec3(2, 1, 0), Vec3(2, -1, 0)};
  const ErrorStats s = error_stats(e);
  // mean (2, 0, 0); var_x = (1 + 1 + 0 + 0) / 4, var_y = (0 + 0 + 1 + 1) / 4.
  EXPECT_DOUBLE_EQ(s.mrse, 1.0);
  // rmse² = mrse² + |mean|²
  EXPECT_DOUBLE_EQ(s.rmse_3d * s.rmse_3d, 1.0 + 4.0);
}

}  // namespace
}  // namespace rtls::eval
