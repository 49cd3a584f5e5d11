#include "rtls/ranging/twr_error.hpp"

namespace rtls::ranging {

TwrIntervals true_intervals(TwrMethod method, double tof, double reply_a, double reply_b) {
  TwrIntervals m;
  m.reply_b = reply_b;
  m.round_a = 2.0 * tof + reply_b;
  if (method == TwrMethod::kAds) {
    m.reply_a = 0.0;
    m.round_b = 2.0 * tof;
  } else {
    m.reply_a = reply_a;
    m.round_b = 2.0 * tof + reply_a;
  }
  return m;
}

TwrIntervals perturb(TwrMethod method, const TwrIntervals& exact, double tof, const TwrErrorModel& e) {
  TwrIntervals m;
  m.round_a = (1.0 + e.e_a + e.xi_aba) * exact.round_a;
  m.reply_a = (1.0 + e.e_a) * exact.reply_a;
  m.reply_b = (1.0 + e.e_b) * exact.reply_b;
  m.round_b = method == TwrMethod::kAds ? (1.0 + e.e_b + e.xi_bab) * 2.0 * tof + e.xi_bab * e.t_ack
                                        : (1.0 + e.e_b + e.xi_bab) * exact.round_b;
  return m;
}

double tof_error_exact(TwrMethod method, double tof, double reply_a, double reply_b, const TwrErrorModel& e) {
  const TwrIntervals exact = true_intervals(method, tof, reply_a, reply_b);
  return time_of_flight(method, perturb(method, exact, tof, e)) - tof;
}

double tof_error_closed_form(TwrMethod method, double tof, double t_pa, double t_pb, const TwrErrorModel& e) {
  const double ea = e.e_a, eb = e.e_b, xa = e.xi_aba, xb = e.xi_bab;
  switch (method) {
    case TwrMethod::kSs:  // (3.15)
      return tof * (ea + xa) + 0.5 * (ea - eb) * t_pb + 0.5 * xa * t_pb;
    case TwrMethod::kSds:  // (3.17)
      return 0.5 * tof * (ea + eb + xb + xa) + 0.25 * (ea - eb) * (t_pb - t_pa) +
             0.25 * (xb * t_pa + xa * t_pb);
    case TwrMethod::kAltDs: {  // (3.20) plus the T-proportional drift term
      const double c1 = xb * (1.0 + ea) + xa * (1.0 + eb) + xb * xa;
      const double c2 = 2.0 + ea + eb + xb;
      const double c3 = 2.0 + ea + eb + xa;
      const double den = c2 * t_pa + c3 * t_pb;
      const double delay_term = den > 0.0 ? c1 * t_pa * t_pb / den : 0.0;
      return delay_term + 0.5 * tof * (ea + eb);
    }
    case TwrMethod::kAds:  // (3.22)
      return 0.5 * tof * (ea + eb + xa + xb) + 0.25 * (ea - eb) * t_pb + 0.25 * xa * t_pb +
             0.25 * xb * e.t_ack;
  }
  return 0.0;
}

}  // namespace rtls::ranging
