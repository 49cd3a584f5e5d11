// Wired / fibre synchronisation (the fire-rescue system, tdoa-wls-crlb-autopositioning.md §1.1): every
// anchor's reception event travels over its own fibre of known delay L_i to one time-to-digital
// converter, which counts the time between the events in steps of q (25 ps for the ATMD-GPX).
//
//   reading_i = t_i + L_i                          (common timebase, s)
//   TDC count = floor((reading_B − reading_A) / q)
//   t_B − t_A ≈ (count + ½)·q − (L_B − L_A)
//
// The mid-step reconstruction makes the quantisation error uniform on [−q/2, q/2): mean 0,
// σ = q/√12 (7.22 ps = 2.16 mm of range difference for q = 25 ps).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <utility>
#include <vector>

namespace rtls::ranging {

/// TDC count of an interval (s) at resolution q > 0 (s).
inline int64_t tdc_count(double interval, double q) { return static_cast<int64_t>(std::floor(interval / q)); }
/// Mid-step value of a TDC count, s.
inline double tdc_value(int64_t count, double q) { return (static_cast<double>(count) + 0.5) * q; }
/// Interval as the TDC reports it (count → mid-step value).
inline double tdc_quantise(double interval, double q) {
  return q > 0.0 ? tdc_value(tdc_count(interval, q), q) : interval;
}
/// 1σ of the uniform quantisation error, q/√12.
inline double tdc_sigma(double q) { return q / std::sqrt(12.0); }

class WiredSync {
 public:
  /// cable_delays[i]: s from anchor i's antenna event to the TDC input (fibre + electronics).
  /// Throws std::invalid_argument unless the resolution is > 0 and every delay is finite.
  WiredSync(std::vector<double> cable_delays, double tdc_resolution)
      : delays_(std::move(cable_delays)), q_(tdc_resolution) {
    if (!(q_ > 0.0) || !std::isfinite(q_))
      throw std::invalid_argument("WiredSync: TDC resolution must be > 0");
    for (const double d : delays_)
      if (!std::isfinite(d)) throw std::invalid_argument("WiredSync: cable delays must be finite");
  }

  /// Reception time of anchor i on the common timebase from its reading (s).
  double arrival(int anchor, double reading) const { return reading - delays_[static_cast<size_t>(anchor)]; }
  /// t_B − t_A (s) from a TDC count between the inputs of anchors B and A.
  double difference(int anchor_b, int anchor_a, int64_t count) const {
    return tdc_value(count, q_) -
           (delays_[static_cast<size_t>(anchor_b)] - delays_[static_cast<size_t>(anchor_a)]);
  }
  /// The TDC count the hardware would produce for true reception times t_B, t_A (simulation).
  int64_t measure(int anchor_b, double t_b, int anchor_a, double t_a) const {
    return tdc_count(
        (t_b + delays_[static_cast<size_t>(anchor_b)]) - (t_a + delays_[static_cast<size_t>(anchor_a)]), q_);
  }
  double resolution() const { return q_; }
  int size() const { return static_cast<int>(delays_.size()); }

 private:
  std::vector<double> delays_;
  double q_;
};

}  // namespace rtls::ranging
