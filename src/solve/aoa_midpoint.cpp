// Two-sensor AoA fix: the midpoint of the common perpendicular of the two arrival rays
// (aoa-uncertainty.md §2.3, AC-2..AC-5). Parallel rays → kDegenerateGeometry; an "intersection" behind
// a sensor (λ ≤ 0) → kNoSolution. Exactly two AoAs are taken (aoa-ls handles more).
//
// 2D mode (options.fixed_height = H): the point of the plane z = H with the least sum of squared
// distances to the two rays (aoa::rays_least_squares with z fixed); λ_i = u_iᵀ(p − s_i) must be > 0.
#include <cmath>

#include "rtls/models/aoa_model.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/solve/aoa_rays.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls {
namespace {

constexpr double kMinSensorSeparation = 1e-3;  // m

}  // namespace

namespace aoa {

RayMidpoint ray_midpoint(const Vec3& a, const Vec3& u, const Vec3& b, const Vec3& v) {
  RayMidpoint out;
  const Vec3 w0 = a - b;
  const double aa = u.dot(u);
  const double bb = u.dot(v);
  const double cc = v.dot(v);
  const double dd = u.dot(w0);
  const double ee = v.dot(w0);
  const double det = aa * cc - bb * bb;
  if (!(aa > 0.0) || !(cc > 0.0) || !(det > kParallelThreshold * aa * cc)) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.message = "AoA rays are (nearly) parallel: the tag is near the line through both sensors";
    return out;
  }
  out.lambda_a = (bb * ee - cc * dd) / det;
  out.lambda_b = (aa * ee - bb * dd) / det;
  const Vec3 ta = a + out.lambda_a * u;
  const Vec3 tb = b + out.lambda_b * v;
  out.p = 0.5 * (ta + tb);
  out.gap = (ta - tb).norm();
  if (!(out.lambda_a > 0.0) || !(out.lambda_b > 0.0)) {
    out.status = SolveStatus::kNoSolution;
    out.message = "AoA rays meet behind a sensor (lambda <= 0): the angles do not fit the sensor layout";
  }
  return out;
}

}  // namespace aoa

SolveResult solve_aoa_midpoint(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  if (auto bad = check_input(anchors, m, o)) return *bad;
  if (m.aoas.empty() && m.count() > 0)
    return failed(SolveStatus::kUnsupported, "aoa-midpoint takes AoAs (use ls / chan / gn for other kinds)");
  if (m.aoas.size() < 2) return failed(SolveStatus::kTooFewMeasurements, "aoa-midpoint needs two AoAs");
  if (m.aoas.size() > 2)
    return failed(SolveStatus::kUnsupported, "aoa-midpoint takes exactly two AoAs (use aoa-ls for more)");

  const AoaMeas& ma = m.aoas[0];
  const AoaMeas& mb = m.aoas[1];
  const Vec3& sa = anchors.position(ma.sensor);
  const Vec3& sb = anchors.position(mb.sensor);
  if ((sa - sb).norm() < kMinSensorSeparation)
    return failed(SolveStatus::kDegenerateGeometry, "the two AoA sensors coincide (closer than 1 mm)");
  const Vec3 u = models::aoa_direction(ma.azimuth, ma.elevation);
  const Vec3 v = models::aoa_direction(mb.azimuth, mb.elevation);

  SolveResult result;
  if (o.fixed_height) {
    const Vec3 origins[2] = {sa, sb};
    const Vec3 dirs[2] = {u, v};
    const double weights[2] = {1.0, 1.0};
    const aoa::RaysFit fit = aoa::rays_least_squares(origins, dirs, weights, o.fixed_height);
    if (fit.status != SolveStatus::kOk) return failed(fit.status, fit.message);
    if (!(u.dot(fit.p - sa) > 0.0) || !(v.dot(fit.p - sb) > 0.0))
      return failed(SolveStatus::kNoSolution,
                    "AoA rays meet behind a sensor (lambda <= 0): the angles do not fit the sensor layout");
    result.p = fit.p;
  } else {
    const aoa::RayMidpoint mid = aoa::ray_midpoint(sa, u, sb, v);
    if (mid.status != SolveStatus::kOk) return failed(mid.status, mid.message);
    result.p = mid.p;
  }
  if (!result.p.allFinite())
    return failed(SolveStatus::kNoSolution, "aoa-midpoint produced a non-finite position");
  const int offset = static_cast<int>(m.ranges.size() + m.tdoas.size());
  result.used = uint64_t{0b11} << offset;
  result.iterations = 0;
  const MeasurementView aoas_only{{}, {}, m.aoas};
  finish_result(anchors, aoas_only, o, result);
  return result;
}

}  // namespace rtls
