// Error statistics of a set of position errors (estimate − truth). Definitions (docs/formats.md):
//   rmse_2d = sqrt(mean(dx² + dy²)), rmse_3d = sqrt(mean(|e|²)),
//   mean/median/p90/p95/max of the 3-D error norms |e|,
//   mrse = sqrt(var(dx) + var(dy) + var(dz)), population variances (÷ n): the spread of the errors
//          about their mean, i.e. precision with the bias removed (rmse² = mrse² + |mean e|²).
// Percentiles interpolate linearly between order statistics (numpy's default, Hyndman–Fan type 7).
// For 2-D scoring the caller passes errors with dz = 0, which makes every "3d" figure horizontal.
#pragma once

#include <span>

#include "rtls/core/types.hpp"

namespace rtls::eval {

struct ErrorStats {
  int n = 0;
  double rmse_2d = kNaN;
  double rmse_3d = kNaN;
  double mean_3d = kNaN;
  double median_3d = kNaN;
  double p90_3d = kNaN;
  double p95_3d = kNaN;
  double max_3d = kNaN;
  double mrse = kNaN;
};

/// All NaN (n = 0) for an empty set.
ErrorStats error_stats(std::span<const Vec3> errors);

/// p in [0, 1] (clamped) of ascending values: x[h] interpolated at h = p·(n − 1). NaN if empty.
double percentile(std::span<const double> sorted, double p);

}  // namespace rtls::eval
