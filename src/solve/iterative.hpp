// Shared Gauss–Newton / Levenberg–Marquardt iteration over the stacked, whitened system. Private to the
// solve layer; the public entry points are solve_gn, solve_lm, solve_robust and solve_hybrid.
#pragma once

#include <array>

#include "rtls/models/linear_system.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::detail {

enum class Step { kGaussNewton, kLevenbergMarquardt };

/// Measurements copied into fixed storage so that their weights can be changed (IRLS) without heap use.
using MeasurementCopy = MeasurementArrays;

struct IterationReport {
  SolveStatus status = SolveStatus::kOk;
  const char* message = "";
  Vec3 p = nan_vec3();
  int iterations = 0;
  bool converged = false;
};

/// Iterates from p0 until the step is below options.tolerance or max_iterations is reached.
IterationReport iterate(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& options,
                        const Vec3& p0, Step step);

/// Unknowns of the mode (2 with a fixed height, else 3).
inline int unknowns(const SolveOptions& o) { return o.fixed_height ? 2 : 3; }

/// Common checks before iterating: validity, enough rows. Fills result.status/message on failure.
bool precheck(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o, SolveResult& result);

/// Sets the used bits for every measurement.
uint64_t all_used(const MeasurementView& m);

}  // namespace rtls::detail
