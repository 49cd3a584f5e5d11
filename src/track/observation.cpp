#include "rtls/track/observation.hpp"

#include <cmath>

#include "rtls/models/kinds.hpp"

namespace rtls::track {

models::ScalarPrediction predict_obs(const ScalarObs& o, const AnchorSet& anchors, const Vec3& p) {
  return std::visit(
      [&](const auto& m) {
        const auto pred = models::predict(m, anchors, p);
        models::ScalarPrediction out;
        out.value = pred.value(o.row);
        out.jacobian = pred.tag.row(o.row);
        out.valid = pred.valid;
        return out;
      },
      o.source);
}

bool predict_values(const ScalarObs& o, const AnchorSet& anchors, const Vec3* p, int n, double* out) {
  return std::visit(
      [&](const auto& m) {
        using M = models::Model<std::remove_cvref_t<decltype(m)>>;
        const auto a = models::anchor_positions(m, anchors);
        for (int i = 0; i < n; ++i) {
          const auto pred = M::predict(m, a, p[i]);
          if (!pred.valid) return false;
          out[i] = pred.value(o.row);
        }
        return true;
      },
      o.source);
}

double innovation(const ScalarObs& o, double predicted) {
  const double nu = o.z - predicted;
  return o.angle() ? models::wrap_angle(nu) : nu;
}

uint32_t row_identity(const ScalarObs& o) {
  const auto a = static_cast<uint32_t>(o.anchors[0] + 1) & 0xFFFu;
  const auto b = static_cast<uint32_t>(o.anchors[1] + 1) & 0xFFFu;
  return 1u + ((static_cast<uint32_t>(o.source.index()) & 0xFu) << 25 |
               static_cast<uint32_t>(o.row & 1) << 24 | a << 12 | b);
}

void collect_observations(const Epoch& epoch, const AnchorSet& anchors, const NoiseModel& noise, ObsList& out,
                          WeightHook hook, void* hook_context) {
  out.n = 0;
  out.impossible = 0;
  out.zero_weight = 0;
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
  models::for_each_measurement(epoch, [&](const auto& x, int meas) {
    using K = std::remove_cvref_t<decltype(x)>;
    using M = models::Model<K>;
    const auto idx = M::anchors(x);
    for (int a : idx)
      if (a < 0 || a >= anchors.size()) {
        ++out.impossible;
        return;
      }
    if (M::check(x) != nullptr || !M::possible(x, models::anchor_positions(x, anchors))) {
      ++out.impossible;
      return;
    }
    ScalarObs o;
    o.source = x;
    o.sigma = x.sigma > 0 ? x.sigma : M::default_sigma(noise);
    o.meas = meas;
    const auto z = M::value(x);
    for (int r = 0; r < M::kRows; ++r) {
      o.row = r;
      o.z = z(r);
      o.is_angle = M::kAngle[static_cast<size_t>(r)];
      for (size_t k = 0; k < idx.size(); ++k) {
        o.anchors[k] = idx[k];
        o.bias[k] = M::range_bias(static_cast<int>(k))(r);
      }
      if (!push(o, x.weight)) break;
    }
  });
}

}  // namespace rtls::track
