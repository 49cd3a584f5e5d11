// Gauss–Newton ("Taylor series", Foy 1976) and Levenberg–Marquardt on any mix of ranges, TDOAs and AoAs,
// minimising ‖L⁻¹(z − h(p))‖² with Q = L·Lᵀ the noise covariance of the epoch.
#include "iterative.hpp"
#include "rtls/solve/geometry.hpp"

namespace rtls {
namespace {

SolveResult run(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                detail::Step step) {
  SolveResult result;
  if (!detail::precheck(anchors, m, o, result)) return result;
  const Vec3 p0 = o.initial ? *o.initial : initial_guess(anchors, m, o);
  if (!p0.allFinite()) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "initial guess is not finite";
    return result;
  }
  const detail::IterationReport rep = detail::iterate(anchors, m, o, p0, step);
  result.iterations = rep.iterations;
  if (rep.status != SolveStatus::kOk) {
    result.status = rep.status;
    result.message = rep.message;
    result.p = rep.p;
    if (rep.status == SolveStatus::kDegenerateGeometry) {
      const PointQuality q = evaluate_point(anchors, m, rep.p, o);
      result.weak_direction = q.geometry.weak_direction;
    }
    result.p = nan_vec3();
    return result;
  }
  result.p = rep.p;
  if (!rep.converged) result.flags |= fix_flag::kNotConverged;
  result.used = detail::all_used(m);
  finish_result(anchors, m, o, result);
  if (!result.ok()) result.p = nan_vec3();
  return result;
}

}  // namespace

SolveResult solve_gn(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  return run(anchors, m, o, detail::Step::kGaussNewton);
}

SolveResult solve_lm(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  return run(anchors, m, o, detail::Step::kLevenbergMarquardt);
}

SolveResult solve_hybrid(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  // The AoA paper's reference engine: all angle and time measurements in one LM problem. It is LM on the
  // mixed set; its own name keeps the provenance of the fix visible.
  return run(anchors, m, o, detail::Step::kLevenbergMarquardt);
}

}  // namespace rtls
