// Measurement noise the filter learns: a σ factor per measurement kind (R = (s σ)², σ the
// measurement's own or the configured default), learned from each epoch's posterior residuals.
//
// For a consistent update the residual ε = z − h(x⁺) of a row has the spread √(R − H P⁺ Hᵀ). The
// factor follows the stochastic approximation of a quantile: log s moves by (1{|ε| > q·spread} − p) /
// (2 q φ(q) m), p = P(|z| > q) of the normal, so that the learned σ puts that share of residuals beyond
// q σ. A quantile, not a mean: real residuals are heavy-tailed, and NLOS rows must not inflate it (a
// winsorised mean, the first version, did). The memory m grows from `prior_rows` (the configured σ) to
// `window` rows; s stays within [min_scale, max_scale]. A factor per row identity on top was tried on
// UTIL (pairs differ 5× in spread) and made the median worse (0.256 against 0.234 m): a pair with a
// small spread and a large persistent bias then pulls harder.
//
// Clean Gaussian data: s → 1 and the filter stays efficient (tests/track/adaptive_noise_test.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <variant>

#include "rtls/core/measurement.hpp"
#include "rtls/track/observation.hpp"
#include "rtls/track/row_update.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

struct AdaptiveNoiseOptions {
  bool enabled = true;
  double window = 400.0;     ///< rows: the longest memory of the estimate
  double prior_rows = 40.0;  ///< rows' worth of weight of the configured σ at the start
  double quantile = 1.0;     ///< q: the learned σ puts P(|z| > q) of the normal at this q
  double min_scale = 0.5;    ///< bounds of the learned σ as a factor of the configured one
  double max_scale = 5.0;
};

inline constexpr int kKinds = static_cast<int>(std::variant_size_v<AnyMeasurement>);

class AdaptiveNoise {
 public:
  AdaptiveNoise() { reset(); }
  /// Back to the prior (ρ = 1 for every kind).
  void reset();
  /// σ multiplier of a kind.
  double scale(int kind) const { return scale_[static_cast<size_t>(kind)]; }
  double rows_seen(int kind) const { return n_[static_cast<size_t>(kind)]; }
  /// True when a kind's learned σ stands at max_scale: the measurements disagree more than the noise
  /// model may explain (the tracker then flags its fixes high_residual).
  bool saturated(const AdaptiveNoiseOptions& o) const {
    for (int k = 0; k < kKinds; ++k)
      if (n_[static_cast<size_t>(k)] > 0 && scale_[static_cast<size_t>(k)] >= 0.999 * o.max_scale)
        return true;
    return false;
  }
  /// Multiplies every row's σ by its kind's learned scale (rows as collect_observations built them).
  void apply(ObsList& rows) const;
  /// Learns from the rows of one epoch after its update; `rows` carry the σ apply() gave them, `at`
  /// holds each row linearised at the posterior (linearise_row).
  void learn(const AdaptiveNoiseOptions& o, const ObsList& rows, std::span<const RowLinearisation> at,
             const TrackState& posterior);

 private:
  std::array<double, kKinds> log_scale_{}, scale_{}, n_{};
};

}  // namespace rtls::track
