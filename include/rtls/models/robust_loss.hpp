// The one robust-loss family of uwb-rtls, used by the one-shot robust solver (IRLS on whitened
// residuals), the trackers (R inflation by the normalised innovation) and calibration (the same loss
// handed to Ceres, calib/ceres_loss.hpp). u is a residual in units of its σ, k the loss's threshold in
// σ; the weight is w(u) = ψ(u)/u of the M-estimator:
//   none    w = 1
//   Huber   w = 1 for |u| ≤ k, k/|u| beyond           (never rejects; linear influence)
//   Cauchy  w = 1 / (1 + (u/k)²)                      (soft redescending)
//   Tukey   w = (1 − (u/k)²)² for |u| < k, 0 beyond    (rejects beyond k)
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>

namespace rtls {

enum class Loss : uint8_t { kNone, kHuber, kCauchy, kTukey };

inline double loss_weight(Loss loss, double u, double k) {
  const double a = std::abs(u);
  switch (loss) {
    case Loss::kNone:
      return 1.0;
    case Loss::kHuber:
      return a <= k ? 1.0 : k / a;
    case Loss::kCauchy:
      return 1.0 / (1.0 + (u / k) * (u / k));
    case Loss::kTukey: {
      if (a >= k) return 0.0;
      const double t = 1.0 - (u / k) * (u / k);
      return t * t;
    }
  }
  return 1.0;
}

/// The thresholds with 95 % asymptotic efficiency at the Gaussian (Holland & Welsch).
inline double default_loss_scale(Loss loss) {
  switch (loss) {
    case Loss::kNone:
    case Loss::kHuber:
      return 1.345;
    case Loss::kCauchy:
      return 2.3849;
    case Loss::kTukey:
      return 4.6851;
  }
  return 1.345;
}

/// "none", "huber", "cauchy", "tukey" (the names of the CLI's --loss / --robust).
inline std::string_view loss_name(Loss loss) {
  switch (loss) {
    case Loss::kNone:
      return "none";
    case Loss::kHuber:
      return "huber";
    case Loss::kCauchy:
      return "cauchy";
    case Loss::kTukey:
      return "tukey";
  }
  return "none";
}
inline std::optional<Loss> loss_from_name(std::string_view name) {
  for (Loss l : {Loss::kNone, Loss::kHuber, Loss::kCauchy, Loss::kTukey})
    if (name == loss_name(l)) return l;
  return std::nullopt;
}

}  // namespace rtls
