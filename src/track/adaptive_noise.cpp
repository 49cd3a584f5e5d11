#include "rtls/track/adaptive_noise.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/track/kalman_update.hpp"

namespace rtls::track {

void AdaptiveNoise::reset() {
  log_scale_.fill(0.0);
  scale_.fill(1.0);
  n_.fill(0.0);
}

void AdaptiveNoise::apply(ObsList& rows) const {
  for (int i = 0; i < rows.n; ++i) {
    ScalarObs& o = rows.rows[static_cast<size_t>(i)];
    o.sigma *= scale_[o.source.index()];
  }
}

void AdaptiveNoise::learn(const AdaptiveNoiseOptions& o, const ObsList& rows,
                          std::span<const RowLinearisation> at, const TrackState& posterior) {
  if (!o.enabled) return;
  const double lo = std::log(o.min_scale), hi = std::log(o.max_scale);
  // The share p of |z| above q for a standard normal, and the slope of P(|z| > q) in log σ there
  // (2 q φ(q)): the Newton step of the quantile's stochastic approximation.
  const double q = o.quantile;
  const double p = std::erfc(q / std::sqrt(2.0));
  const double slope = 2.0 * q * std::exp(-0.5 * q * q) / std::sqrt(2.0 * kPi);
  for (int i = 0; i < rows.n && i < static_cast<int>(at.size()); ++i) {
    const ScalarObs& obs = rows.rows[static_cast<size_t>(i)];
    const size_t k = obs.source.index();
    const RowLinearisation& row = at[static_cast<size_t>(i)];
    if (!row.valid || !(row.r > 0.0)) continue;
    // Residual variance R − H P⁺ Hᵀ, floored: a row that dominates the state leaves little residual.
    const double hph = innovation_variance(posterior, row.h, 0.0);  // H P⁺ Hᵀ, without a temporary
    const double var = std::max(row.r - std::max(hph, 0.0), 0.1 * row.r);
    if (!std::isfinite(row.nu) || !std::isfinite(var)) continue;
    const double above = (std::abs(row.nu) > q * std::sqrt(var) ? 1.0 : 0.0) - p;
    double& n = n_[k];
    n = std::min(n + 1.0, o.window);
    const double memory = n + o.prior_rows * std::max(0.0, 1.0 - n / o.window);
    log_scale_[k] = std::clamp(log_scale_[k] + above / (slope * memory), lo, hi);
  }
  for (int k = 0; k < kKinds; ++k)
    scale_[static_cast<size_t>(k)] = std::exp(log_scale_[static_cast<size_t>(k)]);
}

}  // namespace rtls::track
