#include "rtls/eval/evaluate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace rtls::eval {
namespace {

std::vector<TrackPoint> line_truth(const std::string& tag = "") {
  // Straight line p(t) = (2t, 4t, 6t) sampled every 0.1 s on [0, 1].
  std::vector<TrackPoint> truth;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    truth.push_back({t, tag, Vec3(2 * t, 4 * t, 6 * t)});
  }
  return truth;
}

TEST(Interpolate, MidwayAndAtSamples) {
  const std::vector<TrackPoint> truth{{0.0, "", Vec3(0, 0, 0)}, {1.0, "", Vec3(2, 4, 6)}};
  auto r = interpolate(truth, 0.5, 2.0);
  ASSERT_EQ(r.status, InterpStatus::kOk);
  EXPECT_EQ(r.p, Vec3(1, 2, 3));
  r = interpolate(truth, 0.25, 2.0);
  EXPECT_EQ(r.p, Vec3(0.5, 1, 1.5));
  EXPECT_EQ(interpolate(truth, 1.0, 2.0).p, Vec3(2, 4, 6));
  EXPECT_EQ(interpolate(truth, -0.1, 2.0).status, InterpStatus::kOutsideSpan);
  EXPECT_EQ(interpolate(truth, 1.1, 2.0).status, InterpStatus::kOutsideSpan);
  EXPECT_EQ(interpolate(truth, 0.5, 0.5).status, InterpStatus::kGap);
  EXPECT_EQ(interpolate(truth, 0.0, 0.5).status, InterpStatus::kOk);  // on a sample: no gap check
  EXPECT_EQ(interpolate(truth, kNaN, 2.0).status, InterpStatus::kOutsideSpan);
  EXPECT_EQ(interpolate({}, 0.0, 2.0).status, InterpStatus::kOutsideSpan);
}

TEST(Evaluate, ConstantOffsetGivesExactRmse) {
  const auto truth = line_truth();
  std::vector<TrackPoint> est;
  for (int i = 0; i < 20; ++i) {
    const double t = 0.05 * i + 0.01;  // between samples: interpolated
    est.push_back({t, "T", Vec3(2 * t + 0.3, 4 * t + 0.4, 6 * t)});
  }
  const EvalReport r = evaluate(est, truth);
  EXPECT_EQ(r.dims, 3);
  EXPECT_EQ(r.pooled.n, 20);
  EXPECT_NEAR(r.pooled.rmse_2d, 0.5, 1e-12);
  EXPECT_NEAR(r.pooled.rmse_3d, 0.5, 1e-12);
  EXPECT_NEAR(r.pooled.max_3d, 0.5, 1e-12);
  EXPECT_NEAR(r.pooled.mrse, 0.0, 1e-12);
  ASSERT_EQ(r.tags.size(), 1u);
  EXPECT_EQ(r.tags.at("T").n, 20);
}

TEST(Evaluate, SkipsOutsideSpanAndGapsAndCountsThem) {
  std::vector<TrackPoint> truth{
      {0.0, "", Vec3(0, 0, 0)}, {0.4, "", Vec3(0, 0, 0)}, {2.0, "", Vec3(1, 1, 1)}, {2.2, "", Vec3(1, 1, 1)}};
  std::vector<TrackPoint> est{{-0.1, "", Vec3(0, 0, 0)},    // before
                              {0.2, "", Vec3(0, 0, 0)},     // ok
                              {1.0, "", Vec3(0, 0, 0)},     // 0.4 → 2.0 gap 1.6 > 0.5
                              {2.0, "", Vec3(1, 1, 1)},     // on a sample
                              {2.1, "", Vec3(kNaN, 0, 0)},  // non-finite
                              {3.0, "", Vec3(1, 1, 1)}};    // after
  EvalReport r = evaluate(est, truth);
  EXPECT_EQ(r.counts.matched, 2);
  EXPECT_EQ(r.counts.outside_span, 2);
  EXPECT_EQ(r.counts.gap, 1);
  EXPECT_EQ(r.counts.non_finite, 1);
  EXPECT_EQ(r.counts.skipped(), 4);
  EXPECT_EQ(r.pooled.n, 2);
  EvalOptions wide;
  wide.match.max_gap = std::numeric_limits<double>::infinity();
  r = evaluate(est, truth, wide);
  EXPECT_EQ(r.counts.matched, 3);
  EXPECT_EQ(r.counts.gap, 0);
}

TEST(Evaluate, TimeOffsetIsAddedToEstimateTimes) {
  const auto truth = line_truth();
  // Estimates stamped 0.2 s early: at their own t they sit where truth is at t + 0.2.
  std::vector<TrackPoint> est;
  for (int i = 0; i <= 8; ++i) {
    const double t = 0.1 * i;
    est.push_back({t, "", Vec3(2 * (t + 0.2), 4 * (t + 0.2), 6 * (t + 0.2))});
  }
  EvalOptions opt;
  EXPECT_GT(evaluate(est, truth, opt).pooled.rmse_3d, 0.1);
  opt.match.time_offset = 0.2;
  const EvalReport r = evaluate(est, truth, opt);
  EXPECT_EQ(r.pooled.n, 9);
  EXPECT_NEAR(r.pooled.rmse_3d, 0.0, 1e-12);
}

TEST(Evaluate, PerTagWhenTruthIsTagged) {
  auto truth = line_truth("a");
  for (auto p : line_truth("b")) {
    p.p += Vec3(10, 0, 0);
    truth.push_back(p);
  }
  std::vector<TrackPoint> est;
  for (int i = 0; i < 4; ++i) {
    const double t = 0.1 + 0.2 * i;
    est.push_back({t, "a", Vec3(2 * t + 1.0, 4 * t, 6 * t)});       // error 1 along x
    est.push_back({t, "b", Vec3(2 * t + 10, 4 * t, 6 * t + 3.0)});  // error 3 along z
    est.push_back({t, "c", Vec3(0, 0, 0)});                         // no truth for c
  }
  const EvalReport r = evaluate(est, truth);
  EXPECT_EQ(r.counts.no_truth, 4);
  EXPECT_EQ(r.pooled.n, 8);
  ASSERT_EQ(r.tags.size(), 2u);
  EXPECT_NEAR(r.tags.at("a").rmse_3d, 1.0, 1e-12);
  EXPECT_NEAR(r.tags.at("a").rmse_2d, 1.0, 1e-12);
  EXPECT_NEAR(r.tags.at("b").rmse_3d, 3.0, 1e-12);
  EXPECT_NEAR(r.tags.at("b").rmse_2d, 0.0, 1e-12);
  EXPECT_NEAR(r.pooled.rmse_3d, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(r.pooled.median_3d, 2.0, 1e-12);
}

TEST(Evaluate, UntaggedTruthServesEveryTag) {
  const auto truth = line_truth();
  const std::vector<TrackPoint> est{{0.5, "x", Vec3(1, 2, 3)}, {0.5, "y", Vec3(1, 2, 4)}};
  const EvalReport r = evaluate(est, truth);
  EXPECT_EQ(r.pooled.n, 2);
  EXPECT_NEAR(r.tags.at("x").rmse_3d, 0.0, 1e-12);
  EXPECT_NEAR(r.tags.at("y").rmse_3d, 1.0, 1e-12);
}

TEST(Evaluate, TwoDimensionalEstimates) {
  const auto truth = line_truth();
  const std::vector<TrackPoint> est{{0.5, "", Vec3(1.3, 2.4, kNaN)}, {0.2, "", Vec3(0.4, 0.8, kNaN)}};
  EvalReport r = evaluate(est, truth);  // auto → 2-D
  EXPECT_EQ(r.dims, 2);
  EXPECT_EQ(r.pooled.n, 2);
  EXPECT_NEAR(r.pooled.rmse_2d, std::sqrt(0.25 / 2), 1e-12);
  EXPECT_TRUE(std::isnan(r.pooled.rmse_3d)) << "2-D: no 3-D RMSE was measured, none is reported";
  EXPECT_NEAR(r.pooled.max_3d, 0.5, 1e-12);  // the horizontal error in 2-D
  // Forcing 3-D drops points without z.
  EvalOptions opt;
  opt.dims = Dims::k3d;
  r = evaluate(est, truth, opt);
  EXPECT_EQ(r.pooled.n, 0);
  EXPECT_EQ(r.counts.non_finite, 2);
  // Forcing 2-D ignores a finite z error.
  const std::vector<TrackPoint> est3{{0.5, "", Vec3(1.3, 2.4, 100.0)}};
  opt.dims = Dims::k2d;
  r = evaluate(est3, truth, opt);
  EXPECT_EQ(r.dims, 2);
  EXPECT_NEAR(r.pooled.rmse_2d, 0.5, 1e-12);
  EXPECT_NEAR(r.pooled.max_3d, 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(r.pooled.rmse_3d));
}

}  // namespace
}  // namespace rtls::eval
