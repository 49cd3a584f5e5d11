#include "rtls/track/adaptive_noise.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/track/row_update.hpp"

namespace rtls::track {

void AdaptiveNoise::reset() {
  rho_.fill(1.0);
  scale_.fill(1.0);
  n_.fill(0.0);
}

void AdaptiveNoise::apply(ObsList& rows) const {
  for (int i = 0; i < rows.n; ++i) {
    ScalarObs& o = rows.rows[static_cast<size_t>(i)];
    o.sigma *= scale_[o.source.index()];
  }
}

void AdaptiveNoise::learn(const AdaptiveNoiseOptions& o, const ObsList& rows, const AnchorSet& anchors,
                          const TrackState& posterior) {
  if (!o.enabled) return;
  const double lo = o.min_scale * o.min_scale, hi = o.max_scale * o.max_scale;
  const std::array<double, kKinds> applied = rho_;  // the ratios the rows' σ carry
  for (int i = 0; i < rows.n; ++i) {
    const ScalarObs& obs = rows.rows[static_cast<size_t>(i)];
    const size_t k = obs.source.index();
    const RowLinearisation row = linearise_row(obs, anchors, posterior, posterior.x);
    if (!row.valid || !(row.r > 0.0)) continue;
    const double base = row.r / applied[k];  // σ² before the learned ratio
    const double hph = (row.h * posterior.P * row.h.transpose())(0, 0);
    const double limit = o.clip * o.clip * row.r;
    const double sample = (std::min(row.nu * row.nu, limit) + std::max(hph, 0.0)) / base;
    if (!std::isfinite(sample)) continue;
    double& n = n_[k];
    n = std::min(n + 1.0, o.window);
    const double weight = 1.0 / (n + o.prior_rows * std::max(0.0, 1.0 - n / o.window));
    rho_[k] = std::clamp(rho_[k] + weight * (sample - rho_[k]), lo, hi);
    scale_[k] = std::sqrt(rho_[k]);
  }
}

}  // namespace rtls::track
