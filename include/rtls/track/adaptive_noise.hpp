// Measurement noise the filter learns: one variance ratio ρ per measurement kind (R = ρ·σ², σ the
// measurement's own or the configured default), estimated from each epoch's post-update residuals.
//
// For a consistent linear update the residual ε = z − h(x⁺) of a row has E[ε²] = R − H P⁺ Hᵀ, so
// (ε² + H P⁺ Hᵀ)/σ² is an unbiased sample of ρ (the residual-based covariance matching of Mehra; the
// variational-Bayes noise update of Särkkä & Nummenmaa has the same form). Each sample is winsorised:
// ε at `clip`·sqrt(ρ σ²), so an NLOS row moves ρ by a bounded amount and a wrong ρ still moves
// towards the data (rows the gate rejected count, clipped, otherwise a ρ that is too small would
// keep rejecting the very rows that say so). The estimate is an exponentially forgetting mean
// whose memory grows from `prior_rows` (the configured σ as a prior) to `window` rows, bounded to
// [min_scale², max_scale²].
//
// Clean Gaussian data: the clipped mean is 0.995 of the variance at clip = 3, so ρ → 1 and the filter
// stays efficient (tests/track/adaptive_noise_test.cpp checks it against the CRLB).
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
  /// σ multiplier of a kind (sqrt ρ).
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
