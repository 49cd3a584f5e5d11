// TDOA (range difference) measurement model, ddiff(A, B) = |p − B| − |p − A|:
//   h(p) = |p − b| − |p − a|,   ∂h/∂p = u_bᵀ − u_aᵀ,   ∂h/∂a = u_aᵀ,   ∂h/∂b = −u_bᵀ,
//   u_x = (p − x)/|p − x|
// The differences of one epoch may share anchors, so their noise is correlated (linear_system.cpp).
#pragma once

#include <span>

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

template <>
struct Model<TdoaMeas> {
  static constexpr std::array<bool, 1> kAngle{false};
  static constexpr int kRows = 1, kAnchors = 2;
  static constexpr const char* kUnknownAnchor = "tdoa refers to an unknown anchor";
  static std::array<int, 2> anchors(const TdoaMeas& m) { return {m.anchor_a, m.anchor_b}; }
  static VecN<1> value(const TdoaMeas& m) { return VecN<1>(m.ddiff); }
  static Prediction<1, 2> predict(const TdoaMeas&, const std::array<Vec3, 2>& a, const Vec3& p) {
    const ScalarPrediction ra = predict_range(p, a[0]);
    const ScalarPrediction rb = predict_range(p, a[1]);
    Prediction<1, 2> out;
    out.value(0) = rb.value - ra.value;
    out.tag = rb.jacobian - ra.jacobian;
    out.anchor[0] = ra.jacobian;
    out.anchor[1] = -rb.jacobian;
    out.valid = ra.valid && rb.valid;
    return out;
  }
  static double default_sigma(const NoiseModel& n) { return n.tdoa_sigma; }
  static const char* check(const TdoaMeas& m) {
    if (m.anchor_a == m.anchor_b) return "tdoa pair uses the same anchor twice";
    return std::isfinite(m.ddiff) ? nullptr : "tdoa difference is not finite";
  }
  // Strict: a difference equal to the baseline puts the tag on the line beyond an anchor, where the
  // model's gradient vanishes.
  static bool possible(const TdoaMeas& m, const std::array<Vec3, 2>& a) {
    return std::abs(m.ddiff) < (a[1] - a[0]).norm();
  }
  static VecN<1> range_bias(int k) { return VecN<1>(k == 0 ? -1.0 : 1.0); }
  /// Correlates the differences of one epoch (rows first … first + n − 1, variances already on the
  /// diagonal of q) under TdoaNoise::kCorrelated: Q = D·diag(σ_arr²)·Dᵀ.
  static void correlate(std::span<const TdoaMeas> tdoas, int first, const NoiseModel& noise, RowsSquare& q);
};

}  // namespace rtls::models
