// Whether estimates are honest about their uncertainty: how often the error lies inside the
// estimate's own 95 % / 99 % ellipsoid (NEES = eᵀ P⁻¹ e against the χ² quantile of the scored
// dimensions), the mean NEES per dimension (1 for a consistent estimator), and the large errors —
// all of them and those of fixes that carried none of the suspect flags (fix_flag::kSuspect).
#pragma once

#include <span>

#include "rtls/core/types.hpp"
#include "rtls/eval/match.hpp"

namespace rtls::eval {

struct ConsistencyStats {
  int n = 0;                  ///< points with a finite covariance
  double coverage_95 = kNaN;  ///< share of them inside their own 95 % ellipsoid
  double coverage_99 = kNaN;  ///< … inside their own 99 % ellipsoid
  double mean_nees = kNaN;    ///< mean NEES / dims
  double large_error = 1.0;   ///< m, the threshold of the two counts below
  int large = 0;              ///< points (with or without covariance) with an error above it
  int large_unflagged = 0;    ///< of those, fixes without a suspect flag
};

/// dims 2: the horizontal error and the 2×2 block. A covariance that is not positive definite claims
/// certainty it does not have: such a point counts as outside every ellipsoid.
ConsistencyStats consistency(std::span<const MatchedPoint> points, int dims, double large_error = 1.0);

}  // namespace rtls::eval
