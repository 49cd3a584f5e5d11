// Where a tag is over time. Every kind is turned into a timed polyline once (so the random walk is
// drawn once, from the scenario seed), and position(t) interpolates it:
//   static     points held for `dwell` s each (one point: for ever)
//   waypoints  straight legs at `speed` m/s, optionally looping
//   stairs     waypoints given as (x, y, floor): z = floor height + tag height; a change of floor
//              between two points is a straight stair ramp
//   random     a random walk at `speed` with heading changes of `turn_sigma` rad/√s, reflected in bounds
// A tag may be carried by a person: the body (a vertical cylinder) stands `offset` m behind the tag,
// opposite to the heading (the direction of motion, or `heading` while standing).
#pragma once

#include <cstdint>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::sim {

enum class TrajectoryKind { kStatic, kWaypoints, kStairs, kRandomWalk };

struct TrajectorySpec {
  TrajectoryKind kind = TrajectoryKind::kStatic;
  std::vector<Vec3> points;  ///< static/waypoints: positions; stairs: (x, y, floor index)
  double speed = 1.0;        ///< m/s
  double dwell = 0.0;        ///< s per static point (0 with one point = for ever)
  bool loop = false;
  double tag_height = 0.0;                                    ///< stairs: tag above the floor, m
  double turn_sigma = 0.5;                                    ///< random walk, rad/√s
  Vec3 bounds_min = Vec3::Zero(), bounds_max = Vec3::Zero();  ///< random walk
};

struct CarrierSpec {
  bool enabled = false;
  double offset = 0.3;   ///< m from the body axis to the tag
  double radius = 0.2;   ///< m, body cylinder
  double height = 1.8;   ///< m, top of the body (bottom at the floor below the tag, or 0)
  double heading = 0.0;  ///< rad from +X, used while the tag stands still
};

class Trajectory {
 public:
  /// floors: heights of the site's floors (stairs need them); duration: how long to build it for.
  Trajectory(const TrajectorySpec& spec, const std::vector<double>& floors, double duration, uint64_t seed);

  Vec3 position(double t) const;
  /// Unit horizontal direction of motion at t, or `fallback` (rad) when standing still.
  Vec2 heading(double t, double fallback) const;

 private:
  std::vector<double> t_;
  std::vector<Vec3> p_;
};

/// Axis of the carrier's body for a tag at p heading along h (unit).
Vec2 body_axis(const Vec3& tag, const Vec2& heading, const CarrierSpec& carrier);

}  // namespace rtls::sim
