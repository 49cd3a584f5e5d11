// Layouts and noisy measurement generators for the solver Monte Carlo tests (fixed seeds).
#pragma once

#include <random>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/models/aoa_model.hpp"
#include "rtls/solve/geometry.hpp"

namespace rtls::test {

/// The fire-rescue paper's layout in the assumed 4 m frame: one air anchor at 2.85 m, three ground
/// anchors at 0.50 m (tdoa-wls-crlb-autopositioning.md §0.1).
inline AnchorSet fire_rescue_anchors() {
  return AnchorSet(
      {{"1", {0, 0, 2.85}, 0}, {"2", {0, 4, 0.5}, 0}, {"3", {4, 4, 0.5}, 0}, {"4", {4, 0, 0.5}, 0}});
}

/// An 8-anchor 10 × 8 × 3 m room, anchors alternating between floor-near and ceiling-near heights.
inline AnchorSet room8_anchors() {
  return AnchorSet({{"0", {0, 0, 0.3}, 0},
                    {"1", {10, 0, 2.8}, 0},
                    {"2", {10, 8, 0.3}, 0},
                    {"3", {0, 8, 2.8}, 0},
                    {"4", {5, 0, 2.9}, 0},
                    {"5", {10, 4, 0.4}, 0},
                    {"6", {5, 8, 2.9}, 0},
                    {"7", {0, 4, 0.4}, 0}});
}

inline std::vector<Vec3> grid(const Vec3& lo, const Vec3& hi, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 f((i + 0.5) / n, (j + 0.5) / n, (k + 0.5) / n);
        out.push_back(lo + f.cwiseProduct(hi - lo));
      }
  return out;
}

inline std::vector<RangeMeas> ranges(const AnchorSet& a, const Vec3& p, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<RangeMeas> out;
  for (int i = 0; i < a.size(); ++i) out.push_back({i, (p - a.position(i)).norm() + n(rng), sigma});
  return out;
}

/// Differences against reference anchor `ref` from per-arrival noise σ_arr (so each has σ √2·σ_arr and
/// they share the reference's noise).
inline std::vector<TdoaMeas> tdoas(const AnchorSet& a, const Vec3& p, double sigma_arr, std::mt19937_64& rng,
                                   int ref = 0) {
  std::normal_distribution<double> n(0.0, sigma_arr);
  std::vector<double> arrival(static_cast<size_t>(a.size()));
  for (int i = 0; i < a.size(); ++i) arrival[static_cast<size_t>(i)] = (p - a.position(i)).norm() + n(rng);
  std::vector<TdoaMeas> out;
  for (int i = 0; i < a.size(); ++i)
    if (i != ref)
      out.push_back({ref, i, arrival[static_cast<size_t>(i)] - arrival[static_cast<size_t>(ref)],
                     std::sqrt(2.0) * sigma_arr});
  return out;
}

inline std::vector<AoaMeas> aoas(const AnchorSet& a, const Vec3& p, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<AoaMeas> out;
  for (int i = 0; i < a.size(); ++i) {
    const auto pred = models::predict_aoa(p, a.position(i));
    out.push_back({i, pred.value(0) + n(rng), pred.value(1) + n(rng), sigma});
  }
  return out;
}

/// sqrt(trace(F⁻¹)) at p for the measurement set (values ignored): the CRLB on the RMSE.
inline double crlb_rms(const AnchorSet& a, const MeasurementView& m, const Vec3& p, const SolveOptions& o) {
  const auto q = evaluate_point(a, m, p, o);
  return std::sqrt(q.geometry.cov.trace());
}

}  // namespace rtls::test
