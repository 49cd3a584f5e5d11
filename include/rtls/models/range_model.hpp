// Range (TOA / TWR) measurement model.
//   h(p) = |p − a|,   ∂h/∂p = (p − a)ᵀ / |p − a|
// At p = a the direction is undefined; the model reports valid = false and a zero Jacobian so that the
// caller can skip the row instead of dividing by zero.
#pragma once

#include "rtls/core/types.hpp"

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

}  // namespace rtls::models
