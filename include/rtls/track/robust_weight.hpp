// Robust update: the measurement variance is inflated, R_eff = R / w(e), by an M-estimator weight of
// the normalised innovation e = ν / sqrt(S) (a one-step IRLS in the innovation domain). Huber keeps
// a linear influence for large e (never rejects, so it can re-converge); Tukey's biweight redescends
// to 0 (w = 0: the row is not used).
#pragma once

#include <cmath>

#include "rtls/solve/options.hpp"

namespace rtls::track {

enum class RobustLoss { kNone, kHuber, kTukey };

inline double robust_weight(RobustLoss loss, double e, double k) {
  const double a = std::abs(e);
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return a <= k ? 1.0 : k / a;
    case RobustLoss::kTukey: {
      if (a >= k) return 0.0;
      const double u = 1.0 - (a / k) * (a / k);
      return u * u;
    }
  }
  return 1.0;
}

}  // namespace rtls::track
