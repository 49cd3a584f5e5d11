// Test helpers for anchor calibration: perturb a surveyed set, score an estimate against it.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/eval/align.hpp"

namespace rtls::test {

/// Every anchor moved by exactly `by` metres in a random direction (seeded).
inline AnchorSet perturb(const AnchorSet& truth, double by, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Anchor> out;
  for (const Anchor& a : truth.all()) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    out.push_back({a.id, a.position + by * dir, a.antenna_delay});
  }
  return AnchorSet(std::move(out));
}

/// RMS over anchors of the position error (m).
inline double rms_error(const AnchorSet& est, const AnchorSet& truth) {
  double ss = 0;
  for (int i = 0; i < truth.size(); ++i) ss += (est.position(i) - truth.position(i)).squaredNorm();
  return std::sqrt(ss / truth.size());
}

/// Per-anchor error after the best rigid fit of the estimate onto the truth (m); empty if no fit.
inline std::vector<double> shape_errors(const AnchorSet& est, const AnchorSet& truth) {
  std::vector<Vec3> e, t;
  for (int i = 0; i < truth.size(); ++i) {
    e.push_back(est.position(i));
    t.push_back(truth.position(i));
  }
  const auto tf = eval::fit_rigid(e, t, eval::AlignMode::k3d);
  std::vector<double> out;
  if (tf)
    for (size_t i = 0; i < e.size(); ++i) out.push_back((tf->apply(e[i]) - t[i]).norm());
  return out;
}

/// RMS of shape_errors (m): the shape error; NaN if no fit.
inline double shape_error(const AnchorSet& est, const AnchorSet& truth) {
  const std::vector<double> d = shape_errors(est, truth);
  if (d.empty()) return std::nan("");
  double ss = 0;
  for (double x : d) ss += x * x;
  return std::sqrt(ss / static_cast<double>(d.size()));
}

}  // namespace rtls::test
