// The simulated site the tracking tests share: 8 anchors in a 10 × 8 × 3 m room, four high (2.9 m)
// and four low (0.2 m) on alternate corners, as in the UTIL flight arena.
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::track::test {

inline AnchorSet room() {
  return AnchorSet({{"0", {0, 0, 0.2}, 0},
                    {"1", {10, 0, 2.9}, 0},
                    {"2", {10, 8, 0.2}, 0},
                    {"3", {0, 8, 2.9}, 0},
                    {"4", {0, 0, 2.9}, 0},
                    {"5", {10, 0, 0.2}, 0},
                    {"6", {10, 8, 2.9}, 0},
                    {"7", {0, 8, 0.2}, 0}});
}

/// A tag circling in the room at 10 Hz for 60 s, ranged by every anchor with σ = 10 cm, with a 5 s
/// outage (30–35 s) after which the track restarts; truth gets the true position of each epoch.
inline std::vector<Epoch> circling_tag(const AnchorSet& a, uint64_t seed, std::vector<Vec3>& truth) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.10);
  std::vector<Epoch> epochs;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k;
    if (t > 30.0 && t < 35.0) continue;
    const Vec3 p(5 + 2.5 * std::cos(0.3 * t), 4 + 2.0 * std::sin(0.3 * t), 1.2);
    Epoch e;
    e.t = t;
    e.tag = "T";
    for (int i = 0; i < a.size(); ++i)
      e.ranges.push_back({i, (p - a.position(i)).norm() + noise(rng), 0.10, 1.0, kNaN});
    epochs.push_back(std::move(e));
    truth.push_back(p);
  }
  return epochs;
}

}  // namespace rtls::track::test
