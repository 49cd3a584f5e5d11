#include "rtls/sim/tdoa_blinks.hpp"

#include <cmath>

namespace rtls::sim {

Epoch tdoa_blink(const AnchorSet& anchors, const Vec3& tag_position, double t, const TdoaBlinkOptions& o,
                 std::mt19937_64& rng) {
  std::normal_distribution<double> jitter(0.0, o.arrival_jitter);
  Epoch e;
  e.t = t;
  const int n = anchors.size();
  const double t_ref = (tag_position - anchors.position(o.reference)).norm() / o.speed_of_light + jitter(rng);
  // 1σ of one difference: two arrivals' jitter plus uniform quantisation (step²/12).
  const double q = o.tdc_resolution;
  const double sigma_t = std::sqrt(2.0 * o.arrival_jitter * o.arrival_jitter + q * q / 12.0);
  for (int i = 0; i < n; ++i) {
    if (i == o.reference) continue;
    const double t_i = (tag_position - anchors.position(i)).norm() / o.speed_of_light + jitter(rng);
    double dt = t_i - t_ref;
    if (q > 0.0) dt = std::round(dt / q) * q;
    e.tdoas.push_back({o.reference, i, dt * o.speed_of_light, sigma_t * o.speed_of_light});
  }
  return e;
}

}  // namespace rtls::sim
