#include "rtls/calib/aoa_correction.hpp"

#include <algorithm>
#include <numeric>

namespace rtls::calib {

Vec3 correction_vector(std::span<const ReferenceSample> samples) {
  Vec3 kv = Vec3::Zero();
  for (const auto& s : samples) kv += s.estimate - s.truth;
  return samples.empty() ? kv : Vec3(kv / static_cast<double>(samples.size()));
}

double sensor_distance(const Vec3& p, std::span<const Vec3> sensors) {
  double d = 0;
  for (const Vec3& s : sensors) d += (p - s).norm();
  return sensors.empty() ? 0.0 : d / static_cast<double>(sensors.size());
}

Vec3 RegionCorrection::offset_at(const Vec3& p) const {
  if (kv.empty()) return global;
  const double rho = sensor_distance(p, sensors);
  if (rho <= centre.front()) return kv.front();
  if (rho >= centre.back()) return kv.back();
  const auto it = std::upper_bound(centre.begin(), centre.end(), rho);
  const size_t k = static_cast<size_t>(it - centre.begin());
  const double f = (rho - centre[k - 1]) / (centre[k] - centre[k - 1]);
  return (1 - f) * kv[k - 1] + f * kv[k];
}

RegionCorrection fit_region_correction(std::span<const ReferenceSample> samples,
                                       std::span<const Vec3> sensors, int regions, int min_samples) {
  RegionCorrection out;
  out.sensors.assign(sensors.begin(), sensors.end());
  out.global = correction_vector(samples);
  if (samples.empty() || regions < 1) return out;
  std::vector<size_t> order(samples.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> rho(samples.size());
  for (size_t k = 0; k < samples.size(); ++k) rho[k] = sensor_distance(samples[k].estimate, sensors);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return rho[a] < rho[b]; });
  const size_t per =
      std::max<size_t>(static_cast<size_t>(std::max(1, min_samples)),
                       (samples.size() + static_cast<size_t>(regions) - 1) / static_cast<size_t>(regions));
  for (size_t start = 0; start < order.size(); start += per) {
    size_t end = std::min(order.size(), start + per);
    if (order.size() - end < static_cast<size_t>(min_samples)) end = order.size();  // merge a short tail
    Vec3 sum = Vec3::Zero();
    double rsum = 0;
    for (size_t k = start; k < end; ++k) {
      sum += samples[order[k]].estimate - samples[order[k]].truth;
      rsum += rho[order[k]];
    }
    const double n = static_cast<double>(end - start);
    out.kv.push_back(sum / n);
    out.centre.push_back(rsum / n);
    if (end == order.size()) break;
  }
  return out;
}

}  // namespace rtls::calib
