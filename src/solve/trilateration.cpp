// Trilateration (positioning-algorithms.md §2, RC-3): the first three ranges of the epoch give two
// mirror-image roots about the plane of their anchors; the rest only pick the root.
//
// Root choice, in this order:
//   1. more than three ranges and at least one extra anchor off the plane (> 1 mm): the root with the
//      smaller weighted squared residual on the extra ranges (not ambiguous; the extras count as used);
//   2. otherwise the choice is ambiguous (fix_flag::kAmbiguous, result.alternative = the other root):
//      a. options.prior set: the root nearer the prior;
//      b. else the root with the LOWER z ("anchors on the ceiling / tripods, tag below them"); when both
//         roots have the same z (a vertical anchor plane) the root on the side of ez = (P2−P1) × (P3−P1).
// Z² < 0 (noise: the spheres do not meet) is clamped to 0 with fix_flag::kClamped; both roots coincide.
//
// 2D mode (options.fixed_height): there is no mirror ambiguity. The first three ranges are reduced to
// horizontal ranges and solved by the linear 2D system (the same as solve_ls on three ranges).
//
// cov / chi² come from all ranges of the epoch at the chosen point (3D) or from the three used (2D).
#include "rtls/solve/trilateration.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "rtls/models/linear_system.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls {
namespace {

/// |Z²| below this (m²) is treated as an exact zero, not as a clamp.
constexpr double kZeroZ2 = 1e-12;
/// Roots closer to the plane than this (m) are one root: no ambiguity to report.
constexpr double kCoincidentRoots = 1e-6;

}  // namespace

TrilaterationRoots trilaterate(const Vec3& p1, const Vec3& p2, const Vec3& p3, double r1, double r2,
                               double r3) {
  TrilaterationRoots out;
  const Vec3 e21 = p2 - p1;
  const Vec3 e31 = p3 - p1;
  const double d = e21.norm();
  if (d < kTrilaterationMinSeparation || e31.norm() < kTrilaterationMinSeparation ||
      (p3 - p2).norm() < kTrilaterationMinSeparation) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.message = "trilateration anchors closer than 1 mm (concentric spheres)";
    return out;
  }
  const Vec3 ex = e21 / d;
  const double i = ex.dot(e31);
  const Vec3 perp = e31 - i * ex;
  const double j = perp.norm();
  if (j < kTrilaterationMinSeparation) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.message = "trilateration anchors are collinear";
    return out;
  }
  const Vec3 ey = perp / j;
  out.ez = ex.cross(ey);
  const double x = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
  const double y = (r1 * r1 - r3 * r3 + i * i + j * j) / (2.0 * j) - (i / j) * x;
  const double z2 = r1 * r1 - x * x - y * y;
  if (z2 < -kZeroZ2) out.clamped = true;
  out.z = std::sqrt(std::max(z2, 0.0));
  const Vec3 base = p1 + x * ex + y * ey;
  out.above = base + out.z * out.ez;
  out.below = base - out.z * out.ez;
  if (!out.above.allFinite() || !out.below.allFinite()) {
    out.status = SolveStatus::kNoSolution;
    out.message = "trilateration produced a non-finite position";
  }
  return out;
}

SolveResult solve_trilateration(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  if (auto bad = check_input(anchors, m, o)) return *bad;
  if (m.ranges.empty() && m.count() > 0)
    return failed(SolveStatus::kUnsupported,
                  "trilateration takes ranges (use chan / aoa-ls / gn for other kinds)");
  if (m.ranges.size() < 3)
    return failed(SolveStatus::kTooFewMeasurements, "trilateration needs three ranges");

  if (o.fixed_height) {
    // The 2D linear solution of exactly three horizontal ranges.
    const MeasurementView first3{m.ranges.first(3), {}, {}};
    return solve_ls(anchors, first3, o);
  }

  const int n = static_cast<int>(m.ranges.size());
  const Vec3& p1 = anchors.position(m.ranges[0].anchor);
  const TrilaterationRoots roots =
      trilaterate(p1, anchors.position(m.ranges[1].anchor), anchors.position(m.ranges[2].anchor),
                  m.ranges[0].range, m.ranges[1].range, m.ranges[2].range);
  if (roots.status != SolveStatus::kOk) return failed(roots.status, roots.message);

  SolveResult result;
  result.used = 0b111;
  result.iterations = 0;
  if (roots.clamped) result.flags |= fix_flag::kClamped;
  result.p = roots.above;
  if (roots.z > kCoincidentRoots) {
    bool discriminating = false;
    for (int k = 3; k < n; ++k)
      if (std::abs(roots.ez.dot(anchors.position(m.ranges[k].anchor) - p1)) > kTrilaterationMinSeparation)
        discriminating = true;
    if (discriminating) {
      auto cost = [&](const Vec3& p) {
        double c = 0.0;
        for (int k = 3; k < n; ++k) {
          const RangeMeas& r = m.ranges[k];
          const double s = models::sigma_of(r, o.noise);
          const double e = ((p - anchors.position(r.anchor)).norm() - r.range) / s;
          c += e * e;
        }
        return c;
      };
      result.p = cost(roots.above) <= cost(roots.below) ? roots.above : roots.below;
      result.used = n >= 64 ? ~uint64_t{0} : (uint64_t{1} << n) - 1;
    } else {
      bool pick_above;
      if (o.prior) {
        pick_above = (roots.above - *o.prior).squaredNorm() <= (roots.below - *o.prior).squaredNorm();
      } else {
        const double dz = roots.above.z() - roots.below.z();
        pick_above = std::abs(dz) < 1e-9 ? true : dz < 0.0;
      }
      result.p = pick_above ? roots.above : roots.below;
      result.alternative = pick_above ? roots.below : roots.above;
      result.flags |= fix_flag::kAmbiguous;
    }
  }
  const MeasurementView ranges_only{m.ranges, {}, {}};
  finish_result(anchors, ranges_only, o, result);
  return result;
}

}  // namespace rtls
