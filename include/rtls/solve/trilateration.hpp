// Geometric trilateration of three spheres (positioning-algorithms.md §2), general frame-transform form:
//   ex = (P2 − P1)/‖P2 − P1‖,  i = ex·(P3 − P1),  ey = normalise(P3 − P1 − i·ex),  j = ey·(P3 − P1),
//   ez = ex × ey,  d = ‖P2 − P1‖
//   X = (r1² − r2² + d²)/(2d),  Y = (r1² − r3² + i² + j²)/(2j) − (i/j)·X,  Z² = r1² − X² − Y²
//   P = P1 + X·ex + Y·ey ± Z·ez
// Lower-level than solve_trilateration (solvers.hpp), exposed for tests and for callers that want both
// roots without a SolveResult.
#pragma once

#include "rtls/core/types.hpp"
#include "rtls/solve/result.hpp"

namespace rtls {

/// Anchors closer than this are rejected as concentric (and a third anchor closer than this to the line
/// through the first two as collinear), as in the authors' general version.
inline constexpr double kTrilaterationMinSeparation = 1e-3;  // m

struct TrilaterationRoots {
  SolveStatus status = SolveStatus::kOk;  ///< kOk or kDegenerateGeometry
  const char* message = "";
  Vec3 above = nan_vec3();  ///< P1 + X ex + Y ey + Z ez (on the side of ez = ex × ey)
  Vec3 below = nan_vec3();  ///< P1 + X ex + Y ey − Z ez
  Vec3 ez = Vec3::Zero();   ///< unit normal of the anchors' plane, right-handed in the order P1, P2, P3
  double z = 0.0;           ///< Z ≥ 0, the distance of both roots from the plane
  bool clamped = false;     ///< Z² < 0 (spheres do not meet) was clamped to 0
};

TrilaterationRoots trilaterate(const Vec3& p1, const Vec3& p2, const Vec3& p3, double r1, double r2,
                               double r3);

}  // namespace rtls
