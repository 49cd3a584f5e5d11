// Ray–box and ray–cylinder intersection lengths, moving boxes, clocks and trajectories.
#include <gtest/gtest.h>

#include <cmath>

#include "rtls/sim/clock.hpp"
#include "rtls/sim/obstacles.hpp"
#include "rtls/sim/trajectory.hpp"

namespace rtls::sim {
namespace {

TEST(Obstacles, SegmentBoxLength) {
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  EXPECT_NEAR(segment_box_length({-1, 0.5, 0.5}, {2, 0.5, 0.5}, lo, hi), 1.0, 1e-12);       // through
  EXPECT_NEAR(segment_box_length({-1, -1, -1}, {2, 2, 2}, lo, hi), std::sqrt(3.0), 1e-12);  // diagonal
  EXPECT_NEAR(segment_box_length({0.5, 0.5, 0.5}, {3, 0.5, 0.5}, lo, hi), 0.5, 1e-12);      // starts inside
  EXPECT_NEAR(segment_box_length({0.2, 0.5, 0.5}, {0.7, 0.5, 0.5}, lo, hi), 0.5, 1e-12);    // inside
  EXPECT_EQ(segment_box_length({-1, 2, 0.5}, {2, 2, 0.5}, lo, hi), 0.0);         // parallel, outside
  EXPECT_EQ(segment_box_length({-2, 0.5, 0.5}, {-1, 0.5, 0.5}, lo, hi), 0.0);    // stops short
  EXPECT_EQ(segment_box_length({0.5, 0.5, 1.0}, {0.5, 0.5, 3.0}, lo, hi), 0.0);  // starts on the face
}

TEST(Obstacles, ChordThroughTwoParallelFacesReportsThicknessAndIncidence) {
  // A 1 cm slab, the segment leaving its top face obliquely: d = (0.6, 0, −0.51).
  const Vec3 lo(0, 0, 0), hi(1, 1, 0.01);
  const BoxChord c = segment_box_chord({0.2, 0.5, 0.01}, {0.8, 0.5, -0.5}, lo, hi);
  const double len = std::hypot(0.6, 0.51);
  EXPECT_NEAR(c.length, 0.01 / 0.51 * len, 1e-15);
  EXPECT_NEAR(c.thickness, 0.01, 1e-15);
  EXPECT_NEAR(c.cos_incidence, 0.51 / len, 1e-15);
  // A corner clipped (in through x = 0, out through z = 1) and an end inside: no slab crossing.
  const BoxChord corner = segment_box_chord({-0.5, 0.5, 0.25}, {0.5, 0.5, 1.25}, {0, 0, 0}, {1, 1, 1});
  EXPECT_NEAR(corner.length, 0.25 * std::sqrt(2.0), 1e-12);
  EXPECT_EQ(corner.thickness, 0.0);
  EXPECT_EQ(segment_box_chord({0.5, 0.5, 0.5}, {0.5, 0.5, 3}, {0, 0, 0}, {1, 1, 1}).thickness, 0.0);
  EXPECT_EQ(segment_box_chord({-1, 2, 0.5}, {2, 2, 0.5}, {0, 0, 0}, {1, 1, 1}).length, 0.0);
}

TEST(Obstacles, SegmentCylinderLength) {
  const Vec2 axis(0, 0);
  EXPECT_NEAR(segment_cylinder_length({-2, 0, 1}, {2, 0, 1}, axis, 0.2, 0, 1.8), 0.4, 1e-12);
  EXPECT_NEAR(segment_cylinder_length({-2, 0.1, 1}, {2, 0.1, 1}, axis, 0.2, 0, 1.8), 2 * std::sqrt(0.03),
              1e-12);
  EXPECT_EQ(segment_cylinder_length({-2, 0.3, 1}, {2, 0.3, 1}, axis, 0.2, 0, 1.8), 0.0);
  EXPECT_EQ(segment_cylinder_length({-2, 0, 2.0}, {2, 0, 2.0}, axis, 0.2, 0, 1.8), 0.0);  // above the head
  // Rising through the top: only the part below z = 1.8 counts (x from −0.2 to 0 at slope 1 → 0.2·√2).
  EXPECT_NEAR(segment_cylinder_length({-2, 0, -0.2}, {2, 0, 3.8}, axis, 0.2, 0, 1.8), 0.2 * std::sqrt(2.0),
              1e-12);
}

TEST(Obstacles, MovingBoxOscillates) {
  Box b{"m", {0, 0, 0}, {1, 1, 1}, 0, {0.5, 0, 0}, 4.0};
  EXPECT_NEAR(box_at(b, 1.0).min.x(), 0.5, 1e-12);  // quarter period: full amplitude
  EXPECT_NEAR(box_at(b, 3.0).min.x(), -0.5, 1e-12);
  EXPECT_NEAR(box_at(b, 2.0).min.x(), 0.0, 1e-12);
  b.motion_period = 0.0;
  EXPECT_EQ(box_at(b, 1.0).min.x(), 0.0);
}

TEST(Clock, OffsetAndDriftAreExact) {
  Clock c({1e-6, 10.0, 0.0}, 1);
  EXPECT_DOUBLE_EQ(c.error(0.0), 1e-6);
  EXPECT_NEAR(c.error(2.0), 1e-6 + 20e-6, 1e-18);
  EXPECT_DOUBLE_EQ(c.drift(), 10e-6);
}

TEST(Clock, RandomWalkVarianceGrowsLinearly) {
  double s2 = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    Clock c({0.0, 0.0, 1e-9}, static_cast<uint64_t>(i));
    for (int k = 1; k <= 4; ++k) c.error(k * 1.0);
    const double e = c.error(4.0);
    s2 += e * e;
  }
  EXPECT_NEAR(s2 / n, 4.0 * 1e-18, 0.5e-18);  // Var W(4) = σ²·4; MC σ ≈ 4e-18·sqrt(2/2000)
}

TEST(Clock, SyncResiduals) {
  std::mt19937_64 rng(1);
  Clock c({5e-3, 20.0, 0.0}, 1);
  EXPECT_EQ(sync_residual(c, {SyncKind::kFibre, 25e-12, 0.0, 0.1}, 3.0, rng), 0.0);
  EXPECT_NEAR(sync_residual(c, {SyncKind::kNone, 0.0, 0.0, 0.1}, 3.0, rng), 5e-3 + 60e-6, 1e-15);
  // Wireless: drift since the last sync packet (0.25 s into a 1 s interval).
  EXPECT_NEAR(sync_residual(c, {SyncKind::kWireless, 0.0, 0.0, 1.0}, 3.25, rng), 20e-6 * 0.25, 1e-15);
  double s2 = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double r = sync_residual(c, {SyncKind::kWired, 0.0, 1e-10, 0.1}, 3.0, rng);
    s2 += r * r;
  }
  EXPECT_NEAR(std::sqrt(s2 / 4000), 1e-10, 0.05e-10);
}

TEST(Trajectory, WaypointsAtSpeed) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::kWaypoints;
  s.points = {{0, 0, 1}, {4, 0, 1}, {4, 3, 1}};
  s.speed = 2.0;
  const Trajectory t(s, {}, 10.0, 1);
  EXPECT_TRUE(t.position(1.0).isApprox(Vec3(2, 0, 1)));
  EXPECT_TRUE(t.position(3.0).isApprox(Vec3(4, 2, 1)));
  EXPECT_TRUE(t.position(9.0).isApprox(Vec3(4, 3, 1)));  // stays at the end
  EXPECT_TRUE(t.heading(1.0, 0.0).isApprox(Vec2(1, 0)));
  EXPECT_TRUE(t.heading(3.0, 0.0).isApprox(Vec2(0, 1)));
  EXPECT_TRUE(t.heading(9.0, 0.5).isApprox(Vec2(std::cos(0.5), std::sin(0.5))));  // standing: fallback
}

TEST(Trajectory, StaticPointsWithDwellAndLoopingWaypoints) {
  TrajectorySpec s;
  s.points = {{1, 1, 1}, {2, 2, 2}};
  s.dwell = 5.0;
  const Trajectory t(s, {}, 10.0, 1);
  EXPECT_TRUE(t.position(4.0).isApprox(Vec3(1, 1, 1)));
  EXPECT_TRUE(t.position(6.0).isApprox(Vec3(2, 2, 2)));
  s.kind = TrajectoryKind::kWaypoints;
  s.points = {{0, 0, 0}, {1, 0, 0}};
  s.loop = true;
  s.speed = 1.0;
  const Trajectory l(s, {}, 10.0, 1);
  EXPECT_NEAR(l.position(1.5).x(), 0.5, 1e-9);  // back towards the start
  EXPECT_NEAR(l.position(2.5).x(), 0.5, 1e-9);
}

TEST(Trajectory, LoopOverOnePlaceTerminates) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::kWaypoints;
  s.points = {{1, 1, 1}, {1, 1, 1}};
  s.loop = true;
  const Trajectory t(s, {}, 1e6, 1);
  EXPECT_EQ(t.position(5e5), Vec3(1, 1, 1));
}

TEST(Trajectory, StairsClimbBetweenFloors) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::kStairs;
  s.points = {{0, 0, 0}, {3, 0, 0}, {3, 4, 1}};  // along floor 0, then a stair of 4 m to floor 1
  s.tag_height = 1.0;
  s.speed = 1.0;
  const Trajectory t(s, {0.0, 3.0}, 20.0, 1);
  EXPECT_NEAR(t.position(2.0).z(), 1.0, 1e-12);
  const double stair = 5.0;  // sqrt(4² + 3²)
  EXPECT_NEAR(t.position(3.0 + stair / 2).z(), 2.5, 1e-9);
  EXPECT_NEAR(t.position(3.0 + stair).z(), 4.0, 1e-9);
}

TEST(Trajectory, RandomWalkStaysInsideItsBoundsAndIsSeeded) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::kRandomWalk;
  s.points = {{5, 5, 1}};
  s.speed = 1.5;
  s.bounds_min = {0, 0, 0};
  s.bounds_max = {10, 8, 3};
  const Trajectory a(s, {}, 60.0, 9), b(s, {}, 60.0, 9), c(s, {}, 60.0, 10);
  for (double t = 0; t <= 60.0; t += 0.37) {
    const Vec3 p = a.position(t);
    ASSERT_GE(p.x(), 0.0);
    ASSERT_LE(p.x(), 10.0);
    ASSERT_GE(p.y(), 0.0);
    ASSERT_LE(p.y(), 8.0);
    ASSERT_EQ(p, b.position(t));
  }
  EXPECT_NE(a.position(30.0), c.position(30.0));
}

TEST(Trajectory, BodyStandsBehindTheTag) {
  CarrierSpec c;
  c.offset = 0.3;
  EXPECT_TRUE(body_axis({1, 1, 1.3}, {1, 0}, c).isApprox(Vec2(0.7, 1)));
}

}  // namespace
}  // namespace rtls::sim
