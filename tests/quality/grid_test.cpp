// Precision-map grids: parsing "x0:x1:dx,y0:y1:dy,z0:z1:dz" and evaluating CRLB and GDOP over them.
#include "rtls/quality/grid.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rtls/quality/measurement_set.hpp"

namespace rtls::quality {
namespace {

TEST(Grid, ParsesThreeAxesInclusiveOfTheEnd) {
  const auto g = parse_grid("0:4:0.5,-1:1:1,0.8:1.8:0.1");
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->x.count(), 9);
  EXPECT_EQ(g->y.count(), 3);
  EXPECT_EQ(g->z.count(), 11);  // 1e-9 tolerance: 0.8 + 10·0.1 is not exactly 1.8 in binary
  EXPECT_EQ(g->count(), 9 * 3 * 11);
  EXPECT_DOUBLE_EQ(g->x.value(8), 4.0);
}

TEST(Grid, SingleValuesTwoAxesAndNonDividingSteps) {
  const auto g = parse_grid("0:1:0.3,2.5");
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->x.count(), 4);  // 0, 0.3, 0.6, 0.9
  EXPECT_EQ(g->y.count(), 1);
  EXPECT_EQ(g->y.value(0), 2.5);
  EXPECT_EQ(g->z.count(), 1);
  EXPECT_EQ(g->z.value(0), 0.0);
  EXPECT_TRUE(parse_grid("1:1:0,2,3").has_value());  // start == stop: any step
}

TEST(Grid, RejectsMalformedText) {
  for (const char* bad :
       {"", "1", "0:1,0:1", "0:1:0,0:1:1", "1:0:1,0:1:1", "0:1:-1,0:1:1", "a:b:c,0:1:1",
        "0:1:1,0:1:1,0:1:1,0:1:1", "0:1:1:1,0:1:1", "0:1:1, 0:1:1", "0:100:0.0001,0:100:0.01"})
    EXPECT_FALSE(parse_grid(bad).has_value()) << bad;
}

TEST(Grid, EvaluatesEveryPointXFastest) {
  const AnchorSet anchors(
      {{"A1", {0, 0, 2.85}, 0}, {"A2", {0, 4, 0.5}, 0}, {"A3", {4, 4, 0.5}, 0}, {"A4", {4, 0, 0.5}, 0}});
  const MeasurementSet set = tdoa_set_common_reference(anchors, 0, 0.02);
  const auto grid = parse_grid("1:2:0.5,1:3:1,0.8:1.6:0.8");
  ASSERT_TRUE(grid.has_value());
  const auto points = evaluate_grid(anchors, set.view(), *grid, NoiseModel{});
  ASSERT_EQ(points.size(), 3u * 3u * 2u);
  EXPECT_EQ(points[1].p, Vec3(1.5, 1.0, 0.8));
  EXPECT_EQ(points[3].p, Vec3(1.0, 2.0, 0.8));
  EXPECT_EQ(points[9].p, Vec3(1.0, 1.0, 1.6));
  for (const auto& g : points) {
    ASSERT_EQ(g.status, CrlbStatus::kOk);
    EXPECT_EQ(g.crlb_rms, crlb(anchors, set.view(), g.p, NoiseModel{}).rms);
    EXPECT_NEAR(g.gdop, g.crlb_rms / 0.02, 1e-12 * g.gdop);  // uniform σ: GDOP = bound / σ_arrival
  }
}

TEST(Grid, DegeneratePointsAreInfiniteNotNan) {
  const AnchorSet planar(
      {{"a", {0, 0, 0}, 0}, {"b", {4, 0, 0}, 0}, {"c", {4, 4, 0}, 0}, {"d", {0, 4, 0}, 0}});
  const auto points =
      evaluate_grid(planar, toa_set(planar, 0.1).view(), *parse_grid("1:2:1,1,0:1:1"), NoiseModel{});
  ASSERT_EQ(points.size(), 4u);
  for (int i = 0; i < 2; ++i) {  // z = 0: in the anchors' plane
    EXPECT_EQ(points[i].status, CrlbStatus::kDegenerate);
    EXPECT_TRUE(std::isinf(points[i].crlb_rms));
    EXPECT_TRUE(std::isinf(points[i].gdop));
  }
  for (int i = 2; i < 4; ++i) EXPECT_TRUE(std::isfinite(points[i].crlb_rms));
  // In 2D the same grid is fine everywhere.
  for (const auto& g :
       evaluate_grid(planar, toa_set(planar, 0.1).view(), *parse_grid("1:2:1,1,0:1:1"), NoiseModel{}, 2))
    EXPECT_EQ(g.status, CrlbStatus::kOk);
}

TEST(Grid, InvalidOrOversizedSpecGivesNoPoints) {
  const AnchorSet anchors({{"a", {0, 0, 0}, 0}});
  GridSpec bad;
  bad.x = {1.0, 0.0, 1.0};
  EXPECT_TRUE(evaluate_grid(anchors, toa_set(anchors, 0.1).view(), bad, NoiseModel{}).empty());
  GridSpec huge;
  huge.x = {0.0, 999.0, 1.0};
  huge.y = {0.0, 999.0, 1.0};
  huge.z = {0.0, 9.0, 1.0};
  EXPECT_GT(huge.count(), kMaxGridPoints);
  EXPECT_TRUE(evaluate_grid(anchors, toa_set(anchors, 0.1).view(), huge, NoiseModel{}).empty());
}

}  // namespace
}  // namespace rtls::quality
