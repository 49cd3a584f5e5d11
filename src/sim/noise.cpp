#include "rtls/sim/noise.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls::sim {

double range_sigma(const RangeNoise& n, double distance) { return n.sigma + n.sigma_per_m * distance; }

double close_range_bias(const RangeNoise& n, double distance) {
  if (n.close_range <= 0.0 || distance >= n.close_range) return 0.0;
  return n.close_bias * (1.0 - distance / n.close_range);
}

double close_range_sigma(const RangeNoise& n, double distance) {
  if (n.close_range <= 0.0 || distance >= n.close_range) return 0.0;
  return n.close_sigma * (1.0 - distance / n.close_range);
}

double multipath_spike(const RangeNoise& n, std::mt19937_64& rng) {
  if (n.multipath_probability <= 0.0 || n.multipath_scale <= 0.0) return 0.0;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (u(rng) >= n.multipath_probability) return 0.0;
  std::exponential_distribution<double> e(1.0 / n.multipath_scale);
  return e(rng);
}

double quantise(double x, double step) { return step > 0.0 ? std::round(x / step) * step : x; }

namespace {
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}
double unit_open(uint64_t h) { return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53; }
}  // namespace

double hashed_normal(uint64_t seed, uint64_t a, uint64_t b, uint64_t c) {
  const uint64_t h = splitmix64(splitmix64(splitmix64(seed ^ splitmix64(a)) ^ b) ^ c);
  const double u1 = unit_open(h), u2 = unit_open(splitmix64(h));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

double nlos_excess(std::span<const Crossing> crossings, std::span<const Material> materials, uint64_t seed,
                   uint64_t link, std::mt19937_64& rng) {
  double total = 0.0;
  std::normal_distribution<double> g(0.0, 1.0);
  for (const Crossing& c : crossings) {
    const Material& m = materials[static_cast<size_t>(c.material)];
    double x_link = 0.0;
    if (m.excess_median > 0.0)
      x_link = m.excess_median *
               std::exp(m.excess_log_sigma *
                        hashed_normal(seed, link, static_cast<uint64_t>(static_cast<int64_t>(c.obstacle)),
                                      0x4E4C4F53));
    const double jitter = m.excess_jitter + m.excess_jitter_rel * x_link;
    const double dielectric = m.refraction && c.thickness > 0.0
                                  ? refracted_slab_excess(1.0 + m.excess_per_m, c.thickness, c.cos_incidence)
                                  : m.excess_per_m * c.length;
    total += dielectric + x_link + jitter * g(rng);
  }
  return std::max(0.0, total);
}

double nlos_attenuation(std::span<const Crossing> crossings, std::span<const Material> materials) {
  double db = 0.0;
  for (const Crossing& c : crossings) {
    const Material& m = materials[static_cast<size_t>(c.material)];
    db += m.attenuation_db + m.attenuation_db_per_m * c.length;
  }
  return db;
}

}  // namespace rtls::sim
