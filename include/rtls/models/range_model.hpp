// Range (TOA / TWR) measurement model.
//   h(p) = |p − a|,   ∂h/∂p = (p − a)ᵀ / |p − a|
// At p = a the direction is undefined; the model reports valid = false and a zero Jacobian so that the
// caller can skip the row instead of dividing by zero. ∂h/∂a = −∂h/∂p.
#pragma once

#include "rtls/core/measurement.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/measurement_model.hpp"

namespace rtls::models {

struct ScalarPrediction {
  double value = 0.0;
  Row3 jacobian = Row3::Zero();
  bool valid = false;
};

inline constexpr double kMinDistance = 1e-9;  // m

inline ScalarPrediction predict_range(const Vec3& p, const Vec3& anchor) {
  const Vec3 d = p - anchor;
  const double r = d.norm();
  ScalarPrediction out;
  out.value = r;
  if (r < kMinDistance) return out;
  out.jacobian = (d / r).transpose();
  out.valid = true;
  return out;
}

template <>
struct Model<RangeMeas> {
  static constexpr std::array<bool, 1> kAngle{false};
  static constexpr int kRows = 1, kAnchors = 1;
  static constexpr const char* kUnknownAnchor = "range refers to an unknown anchor";
  static std::array<int, 1> anchors(const RangeMeas& m) { return {m.anchor}; }
  static VecN<1> value(const RangeMeas& m) { return VecN<1>(m.range); }
  static Prediction<1, 1> predict(const RangeMeas&, const std::array<Vec3, 1>& a, const Vec3& p) {
    const ScalarPrediction r = predict_range(p, a[0]);
    Prediction<1, 1> out;
    out.value(0) = r.value;
    out.tag = r.jacobian;
    out.anchor[0] = -r.jacobian;
    out.valid = r.valid;
    return out;
  }
  static double default_sigma(const NoiseModel& n) { return n.range_sigma; }
  static const char* check(const RangeMeas& m) {
    return std::isfinite(m.range) ? nullptr : "range is not finite";
  }
  static bool possible(const RangeMeas& m, const std::array<Vec3, 1>&) { return m.range > 0.0; }
  static VecN<1> range_bias(int) { return VecN<1>(1.0); }
};

}  // namespace rtls::models
