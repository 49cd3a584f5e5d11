#include "rtls/track/gating.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace rtls::track {

GateState initial_gate(const GateOptions& o) { return {o.integrator_size, false}; }

bool gate_row(GateState& g, const GateOptions& o, double e, double dt) {
  if (!o.enabled) return true;
  const double a = std::abs(e);
  const double step = std::clamp(dt, 0.0, o.integrator_size);
  g.integrator = std::clamp(g.integrator + (a < o.good ? step : -step), 0.0, o.integrator_size);
  if (g.open && g.integrator > o.close_fraction * o.integrator_size) g.open = false;
  if (!g.open && g.integrator < o.open_fraction * o.integrator_size) g.open = true;
  return g.open || a < o.threshold;
}

double chi2_cdf(int dof, double x) {
  if (x <= 0.0) return 0.0;
  switch (dof) {
    case 1:
      return std::erf(std::sqrt(x / 2.0));
    case 2:
      return 1.0 - std::exp(-x / 2.0);
    default:
      return std::erf(std::sqrt(x / 2.0)) - std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-x / 2.0);
  }
}

double chi2_quantile(int dof, double p) {
  dof = std::clamp(dof, 1, 3);
  double lo = 0.0, hi = 1.0;
  while (chi2_cdf(dof, hi) < p && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_cdf(dof, mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double normal_two_sided(double k) { return std::erf(k / std::numbers::sqrt2); }

}  // namespace rtls::track
