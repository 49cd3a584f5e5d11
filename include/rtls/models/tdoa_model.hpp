// TDOA (range difference) measurement model, ddiff(A, B) = |p − B| − |p − A|:
//   h(p) = |p − b| − |p − a|,   ∂h/∂p = u_bᵀ − u_aᵀ,   u_x = (p − x)/|p − x|
#pragma once

#include "rtls/models/range_model.hpp"

namespace rtls::models {

inline ScalarPrediction predict_tdoa(const Vec3& p, const Vec3& anchor_a, const Vec3& anchor_b) {
  const ScalarPrediction ra = predict_range(p, anchor_a);
  const ScalarPrediction rb = predict_range(p, anchor_b);
  ScalarPrediction out;
  out.value = rb.value - ra.value;
  out.jacobian = rb.jacobian - ra.jacobian;
  out.valid = ra.valid && rb.valid;
  return out;
}

/// A difference can never exceed the baseline between its anchors (triangle inequality).
inline bool tdoa_physically_possible(double ddiff, const Vec3& anchor_a, const Vec3& anchor_b) {
  return std::abs(ddiff) <= (anchor_b - anchor_a).norm();
}

}  // namespace rtls::models
