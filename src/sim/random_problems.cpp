#include "rtls/sim/random_problems.hpp"

#include <random>
#include <string>

#include "rtls/models/aoa_model.hpp"

namespace rtls::sim {

AnchorSet hall_anchors(int n) {
  // Walk the hall's perimeter; heights alternate so that the layout is never coplanar.
  const double w = 20.0, d = 16.0;
  AnchorSet set;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5 * (i / 4)) / n * 2.0 * (w + d);  // arc length along the perimeter
    double x, y;
    if (s < w) {
      x = s, y = 0;
    } else if (s < w + d) {
      x = w, y = s - w;
    } else if (s < 2 * w + d) {
      x = w - (s - w - d), y = d;
    } else {
      x = 0, y = d - (s - 2 * w - d);
    }
    const double z = (i % 2 == 0) ? 0.4 : 3.6;
    set.add({std::to_string(i), {x, y, z}, 0.0});
  }
  return set;
}

ProblemBatch random_problems(MeasurementKind kind, int n_anchors, int count, uint64_t seed,
                             const ProblemOptions& o) {
  ProblemBatch b;
  b.anchors = hall_anchors(n_anchors);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(2.0, 18.0), uy(2.0, 14.0), uz(0.5, 2.5);
  std::normal_distribution<double> noise(0.0, 1.0);
  b.epochs.reserve(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    Epoch e;
    e.t = 0.1 * k;
    e.tag = "0";
    switch (kind) {
      case MeasurementKind::kToa:
        for (int i = 0; i < n_anchors; ++i)
          e.ranges.push_back(
              {i, (p - b.anchors.position(i)).norm() + o.range_sigma * noise(rng), o.range_sigma});
        break;
      case MeasurementKind::kTdoa: {
        const double ref = (p - b.anchors.position(0)).norm() + o.range_sigma * noise(rng);
        for (int i = 1; i < n_anchors; ++i) {
          const double ri = (p - b.anchors.position(i)).norm() + o.range_sigma * noise(rng);
          e.tdoas.push_back({0, i, ri - ref, std::sqrt(2.0) * o.range_sigma});
        }
        break;
      }
      case MeasurementKind::kAoa:
        for (int i = 0; i < n_anchors; ++i) {
          const auto pred = models::predict_aoa(p, b.anchors.position(i));
          e.aoas.push_back({i, pred.value(0) + o.angle_sigma * noise(rng),
                            pred.value(1) + o.angle_sigma * noise(rng), o.angle_sigma});
        }
        break;
    }
    b.epochs.push_back(std::move(e));
    b.truth.push_back(p);
  }
  return b;
}

}  // namespace rtls::sim
