// Innovation gate with open/close hysteresis (the idea of the Crazyflie TDOA "integrator" outlier
// filter, bitcraze/crazyflie-firmware outlierFilterTdoa.c; re-implemented, not copied).
//
// Each row is judged by its normalised innovation e = ν / sqrt(S), S = H P Hᵀ + R.
//   closed: accept if |e| < threshold.
//   the integrator (seconds, 0 … integrator_size) moves by +dt for a row with |e| < good and −dt
//   otherwise; dt is the time the row stands for (the epoch's step shared among its rows).
//   it opens when the integrator drops below open_fraction · size (the filter has been rejecting for
//   a while: after an outage or a divergence it must be allowed to re-converge) and accepts every
//   row until the integrator climbs above close_fraction · size.
#pragma once

namespace rtls::track {

struct GateOptions {
  bool enabled = true;
  double threshold = 3.5;        ///< |e| limit while closed (σ of the innovation)
  double good = 2.0;             ///< |e| below this fills the integrator
  double integrator_size = 0.5;  ///< s
  double open_fraction = 0.1;
  double close_fraction = 0.9;
};

struct GateState {
  double integrator = 0.0;  ///< s
  bool open = false;
};

/// A fresh gate, closed and full (the filter was just initialised from a one-shot fix).
GateState initial_gate(const GateOptions& o);

/// Decides one row and moves the integrator. Returns true if the row may update the filter.
bool gate_row(GateState& g, const GateOptions& o, double e, double dt);

/// chi² cumulative distribution for 1–3 degrees of freedom (closed forms; dof clamped to 1…3).
double chi2_cdf(int dof, double x);
/// chi² quantile for 1–3 degrees of freedom at probability p (closed-form cdf, bisection); used to
/// gate a d-dimensional position fix at the probability of a ±k σ scalar gate.
double chi2_quantile(int dof, double p);
/// Probability inside ±k σ of a standard normal.
double normal_two_sided(double k);

}  // namespace rtls::track
