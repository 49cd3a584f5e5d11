// Simulated inter-anchor surveys for the calibration tests (explicit seeds, no sim-layer code).
#pragma once

#include <random>
#include <string>
#include <vector>

#include "rtls/calib/anchor_calibration.hpp"
#include "rtls/core/inter_anchor.hpp"
#include "rtls/core/types.hpp"

namespace rtls::test {

/// 8 anchors, UTIL-like: four low, four high on a 7 × 8 m footprint.
inline std::vector<Vec3> eight_anchors() {
  return {{0.0, 0.0, 0.2},  {7.0, 0.3, 2.9}, {6.6, 8.0, 0.3}, {-0.2, 7.7, 3.1},
          {3.4, -0.1, 3.0}, {7.1, 4.1, 0.2}, {3.6, 8.1, 2.8}, {0.1, 3.9, 0.25}};
}

/// Calibration options with anchors 0, 1, 2 as origin, x axis and plane. Built in place: assigning the
/// literals trips GCC 12's -Wrestrict false positive at -O3.
inline calib::CalibrationOptions gauge012() {
  calib::CalibrationOptions o;
  o.origin = std::string(1, '0');
  o.x_axis = std::string(1, '1');
  o.plane = std::string(1, '2');
  return o;
}

struct PairBias {
  int i, j;
  double bias;
};

/// One range per pair i < j except the `missing` ones, noise N(0, sigma²), plus biases.
inline std::vector<InterAnchorRange> survey(const std::vector<Vec3>& a, double sigma, std::mt19937_64& rng,
                                            const std::vector<std::pair<int, int>>& missing = {},
                                            const std::vector<PairBias>& biases = {}, int repeats = 1) {
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<InterAnchorRange> out;
  for (int i = 0; i < static_cast<int>(a.size()); ++i)
    for (int j = i + 1; j < static_cast<int>(a.size()); ++j) {
      bool skip = false;
      for (const auto& [mi, mj] : missing) skip = skip || (mi == i && mj == j);
      if (skip) continue;
      double bias = 0;
      for (const auto& b : biases)
        if (b.i == i && b.j == j) bias += b.bias;
      for (int k = 0; k < repeats; ++k)
        out.push_back({std::to_string(i), std::to_string(j),
                       (a[i] - a[j]).norm() + bias + (sigma > 0 ? n(rng) : 0.0), sigma, 0.0});
    }
  return out;
}

}  // namespace rtls::test
