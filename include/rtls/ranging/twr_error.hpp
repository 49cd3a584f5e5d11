// Error models of two-way ranging (ranging-twr.md §6).
//
// Clock drift (IEEE 802.15.4-2011): every interval is scaled by (1 + e) of the clock that measured it;
// e is a fraction (20 ppm = 20e-6). TEEM (dissertation §3.2, eq. 3.14) adds the relative round-trip
// delay errors ξ_ABA, ξ_BAB to the rounds only:
//   round_a' = (1 + e_A + ξ_ABA)·round_a    reply_a' = (1 + e_A)·reply_a
//   round_b' = (1 + e_B + ξ_BAB)·round_b    reply_b' = (1 + e_B)·reply_b
// ADS (eq. 3.22): round_b' = (1 + e_B + ξ_BAB)·2T + ξ_BAB·t_ack.
// The clock-drift model is TEEM with ξ = 0.
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

struct TwrErrorModel {
  double e_a = 0.0;     ///< clock drift of A (fraction): A measures a true τ as (1 + e_a)·τ
  double e_b = 0.0;     ///< clock drift of B
  double xi_aba = 0.0;  ///< relative delay error of A's round trip (fraction)
  double xi_bab = 0.0;  ///< relative delay error of B's round trip
  double t_ack = 0.0;   ///< s, ADS auto-acknowledgement processing time (enters only through ξ_BAB)
};

/// Exact intervals of an exchange with time of flight `tof` and reply times (s). For ADS round_b = 2T
/// and reply_a is not used (0).
TwrIntervals true_intervals(TwrMethod method, double tof, double reply_a, double reply_b);

/// Intervals as the devices measure them under the model (3.14).
TwrIntervals perturb(TwrMethod method, const TwrIntervals& exact, double tof, const TwrErrorModel& model);

/// T̂ − T from applying the method's formula to the perturbed intervals ("exact" evaluation, (3.19)).
double tof_error_exact(TwrMethod method, double tof, double reply_a, double reply_b,
                       const TwrErrorModel& model);

/// T̂ − T in closed form: SS (3.15), SDS (3.17), AltDS (3.20) + ½T(e_A + e_B) (the drift term of the
/// exact form), ADS (3.22). For AltDS this is the T ≪ t_reply approximation; the others are exact to
/// first order in the error terms.
double tof_error_closed_form(TwrMethod method, double tof, double reply_a, double reply_b,
                             const TwrErrorModel& model);

}  // namespace rtls::ranging
