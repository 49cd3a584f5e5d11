#include "rtls/sim/rx_diagnostics.hpp"

#include <algorithm>
#include <cmath>

namespace rtls::sim {

namespace {
constexpr double kKappa = 0.3;
}

double rx_power_dbm(const Link& link) {
  return kPowerAt1m - 20.0 * std::log10(std::max(link.distance, 0.1)) - kKappa * link.attenuation_db;
}

RxDiagnostics rx_diagnostics(double t, const std::string& tag, const std::string& anchor, const Link& link,
                             std::mt19937_64& rng) {
  std::normal_distribution<double> delta0(4.12, 1.13), n_acc(1000.0, 10.0), noise(8.0, 1.0);
  std::uniform_real_distribution<double> share(0.8, 1.2);
  RxDiagnostics d;
  d.t = t;
  d.tag = tag;
  d.anchor = anchor;
  d.rx_power = rx_power_dbm(link);
  d.fp_power = kPowerAt1m - 20.0 * std::log10(std::max(link.distance, 0.1)) - link.attenuation_db -
               std::max(0.0, delta0(rng));
  d.fp_power = std::min(d.fp_power, d.rx_power);
  const double n = std::round(std::clamp(n_acc(rng), 900.0, 1024.0));
  d.rxpacc = n;
  // Invert 5.1: F1² + F2² + F3² = N²·10^((fp + A)/10), split in random shares.
  const double f_sum = n * n * std::pow(10.0, (d.fp_power + kDw1000PowerConstant64) / 10.0);
  const double w1 = share(rng), w2 = share(rng), w3 = share(rng), w = w1 + w2 + w3;
  d.fp_ampl1 = std::sqrt(f_sum * w1 / w);
  d.fp_ampl2 = std::sqrt(f_sum * w2 / w);
  d.fp_ampl3 = std::sqrt(f_sum * w3 / w);
  // Invert 5.2: C = N²·10^((rx + A)/10) / 2¹⁷.
  d.cir_power = n * n * std::pow(10.0, (d.rx_power + kDw1000PowerConstant64) / 10.0) / 131072.0;
  d.std_noise = std::round(std::max(1.0, noise(rng)));
  d.los = link.los ? 1 : 0;
  d.excess = link.excess;
  return d;
}

}  // namespace rtls::sim
