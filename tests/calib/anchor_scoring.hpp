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

/// RMS error after the best rigid fit of the estimate onto the truth: the shape error (m); NaN if no fit.
inline double shape_error(const AnchorSet& est, const AnchorSet& truth) {
  std::vector<Vec3> e, t;
  for (int i = 0; i < truth.size(); ++i) {
    e.push_back(est.position(i));
    t.push_back(truth.position(i));
  }
  const auto tf = eval::fit_rigid(e, t, eval::AlignMode::k3d);
  if (!tf) return std::nan("");
  double ss = 0;
  for (size_t i = 0; i < e.size(); ++i) ss += (tf->apply(e[i]) - t[i]).squaredNorm();
  return std::sqrt(ss / static_cast<double>(e.size()));
}

}  // namespace rtls::test
