#include "rtls/eval/stats.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace rtls::eval {

double percentile(std::span<const double> sorted, double p) {
  if (sorted.empty()) return kNaN;
  p = std::clamp(p, 0.0, 1.0);
  const double h = p * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = h - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

ErrorStats error_stats(std::span<const Vec3> errors) {
  ErrorStats s;
  s.n = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  const double n = static_cast<double>(errors.size());
  std::vector<double> norms;
  norms.reserve(errors.size());
  double sum2d = 0.0;
  double sum3d = 0.0;
  Vec3 mean = Vec3::Zero();
  for (const auto& e : errors) {
    sum2d += e.head<2>().squaredNorm();
    sum3d += e.squaredNorm();
    norms.push_back(e.norm());
    mean += e;
  }
  mean /= n;
  double var = 0.0;
  for (const auto& e : errors) var += (e - mean).squaredNorm();
  std::sort(norms.begin(), norms.end());
  double sum_norm = 0.0;
  for (double v : norms) sum_norm += v;
  s.rmse_2d = std::sqrt(sum2d / n);
  s.rmse_3d = std::sqrt(sum3d / n);
  s.mean_3d = sum_norm / n;
  s.median_3d = percentile(norms, 0.5);
  s.p90_3d = percentile(norms, 0.9);
  s.p95_3d = percentile(norms, 0.95);
  s.max_3d = norms.back();
  s.mrse = std::sqrt(var / n);
  return s;
}

}  // namespace rtls::eval
