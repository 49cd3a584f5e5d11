// Options shared by the one-shot solvers. Defaults live here and only here.
#pragma once

#include <optional>

#include "rtls/core/constants.hpp"
#include "rtls/core/types.hpp"

namespace rtls {

/// How the differences of one epoch are correlated. Infrastructure TDOA (anchors timestamp one blink)
/// shares each anchor's arrival noise between the pairs that use it: Q = D·diag(σ_arr²)·Dᵀ, which for a
/// common reference is σ_arr²(I + 11ᵀ). Independent is right when every difference comes from its own
/// event (e.g. tag-side TDoA2/3 samples grouped by a time window).
enum class TdoaNoise { kCorrelated, kIndependent };

/// Per-kind default 1σ used where a measurement has sigma = 0.
struct NoiseModel {
  double range_sigma = 0.10;        ///< m
  double tdoa_sigma = 0.10;         ///< m, of one difference
  double aoa_sigma = deg2rad(1.0);  ///< rad, of each angle
  TdoaNoise tdoa_noise = TdoaNoise::kCorrelated;
};

enum class Loss { kHuber, kCauchy, kTukey };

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
