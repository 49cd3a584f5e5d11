#include "rtls/track/observation.hpp"

#include <cmath>

#include "rtls/models/aoa_model.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/models/tdoa_model.hpp"

namespace rtls::track {

models::ScalarPrediction predict_obs(const ScalarObs& o, const AnchorSet& anchors, const Vec3& p) {
  switch (o.kind) {
    case ObsKind::kRange:
      return models::predict_range(p, anchors.position(o.anchor_a));
    case ObsKind::kTdoa:
      return models::predict_tdoa(p, anchors.position(o.anchor_a), anchors.position(o.anchor_b));
    case ObsKind::kAzimuth:
    case ObsKind::kElevation: {
      const auto a = models::predict_aoa(p, anchors.position(o.anchor_a));
      const int k = o.kind == ObsKind::kAzimuth ? 0 : 1;
      models::ScalarPrediction out;
      out.value = a.value(k);
      out.jacobian = a.jacobian.row(k);
      out.valid = a.valid;
      return out;
    }
  }
  return {};
}

double innovation(const ScalarObs& o, double predicted) {
  const double nu = o.z - predicted;
  return o.angle() ? models::wrap_angle(nu) : nu;
}

void collect_observations(const Epoch& epoch, const AnchorSet& anchors, const NoiseModel& noise, ObsList& out,
                          WeightHook hook, void* hook_context) {
  out.n = 0;
  out.impossible = 0;
  out.zero_weight = 0;
  int meas = 0;
  auto push = [&](ScalarObs o, double weight) {
    if (hook != nullptr) weight *= hook(epoch, o.meas, hook_context);
    if (!(weight > 0.0)) {
      ++out.zero_weight;
      return false;
    }
    if (out.n >= kMaxRows) return false;
    o.sigma /= std::sqrt(weight);
    out.rows[static_cast<size_t>(out.n++)] = o;
    return true;
  };
  auto valid_index = [&](int i) { return i >= 0 && i < anchors.size(); };
  for (const auto& r : epoch.ranges) {
    ScalarObs o{ObsKind::kRange, r.range, r.sigma > 0 ? r.sigma : noise.range_sigma, r.anchor, -1, meas++};
    if (!valid_index(r.anchor) || !std::isfinite(r.range) || r.range <= 0.0) {
      ++out.impossible;
      continue;
    }
    push(o, r.weight);
  }
  for (const auto& d : epoch.tdoas) {
    ScalarObs o{ObsKind::kTdoa, d.ddiff,    d.sigma > 0 ? d.sigma : noise.tdoa_sigma,
                d.anchor_a,     d.anchor_b, meas++};
    // A difference can never reach the baseline between its anchors (triangle inequality).
    if (!valid_index(d.anchor_a) || !valid_index(d.anchor_b) || d.anchor_a == d.anchor_b ||
        !std::isfinite(d.ddiff) ||
        std::abs(d.ddiff) >= (anchors.position(d.anchor_b) - anchors.position(d.anchor_a)).norm()) {
      ++out.impossible;
      continue;
    }
    push(o, d.weight);
  }
  for (const auto& a : epoch.aoas) {
    const double s = a.sigma > 0 ? a.sigma : noise.aoa_sigma;
    const int m = meas++;
    if (!valid_index(a.sensor) || !std::isfinite(a.azimuth) || !std::isfinite(a.elevation)) {
      ++out.impossible;
      continue;
    }
    if (push({ObsKind::kAzimuth, a.azimuth, s, a.sensor, -1, m}, a.weight))
      push({ObsKind::kElevation, a.elevation, s, a.sensor, -1, m}, a.weight);
  }
}

}  // namespace rtls::track
