// Options shared by the one-shot solvers. Defaults live here and only here (the default noise in
// models/noise_model.hpp).
#pragma once

#include <optional>

#include "rtls/core/constants.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/noise_model.hpp"
#include "rtls/models/robust_loss.hpp"

namespace rtls {

struct SolveOptions {
  NoiseModel noise;
  /// 2D mode: solve x, y with z fixed at this height (planar anchor layouts).
  std::optional<double> fixed_height;
  /// Starting point for the iterative solvers; otherwise a closed-form solver provides one.
  std::optional<Vec3> initial;
  /// Prior position used to pick between two admissible roots (previous fix, known floor).
  std::optional<Vec3> prior;
  int max_iterations = 30;
  double tolerance = 1e-7;  ///< m; stop when the step is shorter
  /// Robust loss and its threshold in units of σ (defaults: 95 % efficiency constants).
  Loss loss = Loss::kHuber;
  std::optional<double> loss_scale;
  /// A fix whose information matrix has condition number above this is flagged weak_geometry; above
  /// max_condition² (or a rank deficit) it is rejected as degenerate.
  double max_condition = 1e6;
  /// Only the position is wanted (a start point for an iterative solver): finish_result then skips the
  /// covariance, chi² and geometry checks. Such a result has cov = NaN and never becomes a Fix.
  bool position_only = false;
};

}  // namespace rtls
