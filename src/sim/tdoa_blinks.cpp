#include "rtls/sim/tdoa_blinks.hpp"

#include <cmath>

namespace rtls::sim {

std::vector<TdoaMeas> tdoas_from_arrivals(std::span<const double> arrivals, int reference,
                                          const TdoaBlinkOptions& o) {
  std::vector<TdoaMeas> out;
  const double t_ref = arrivals[static_cast<size_t>(reference)];
  if (!std::isfinite(t_ref)) return out;
  // 1σ of one difference: two arrivals' jitter plus uniform quantisation (step²/12).
  const double q = o.tdc_resolution;
  const double sigma_t = std::sqrt(2.0 * o.arrival_jitter * o.arrival_jitter + q * q / 12.0);
  for (size_t i = 0; i < arrivals.size(); ++i) {
    if (static_cast<int>(i) == reference || !std::isfinite(arrivals[i])) continue;
    double dt = arrivals[i] - t_ref;
    if (q > 0.0) dt = std::round(dt / q) * q;
    out.push_back({reference, static_cast<int>(i), dt * o.speed_of_light, sigma_t * o.speed_of_light});
  }
  return out;
}

Epoch tdoa_blink(const AnchorSet& anchors, const Vec3& tag_position, double t, const TdoaBlinkOptions& o,
                 std::mt19937_64& rng) {
  std::normal_distribution<double> jitter(0.0, o.arrival_jitter);
  Epoch e;
  e.t = t;
  const int n = anchors.size();
  std::vector<double> arrivals(static_cast<size_t>(n));
  // The reference is drawn first so that a seed gives the same blink as before the refactor.
  arrivals[static_cast<size_t>(o.reference)] =
      (tag_position - anchors.position(o.reference)).norm() / o.speed_of_light + jitter(rng);
  for (int i = 0; i < n; ++i) {
    if (i == o.reference) continue;
    arrivals[static_cast<size_t>(i)] =
        (tag_position - anchors.position(i)).norm() / o.speed_of_light + jitter(rng);
  }
  e.tdoas = tdoas_from_arrivals(arrivals, o.reference, o);
  return e;
}

}  // namespace rtls::sim
