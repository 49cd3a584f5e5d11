// AoA measurement model: azimuth θ and elevation φ (polar angle from +Z) of the tag seen from a sensor.
//   d = p − s,  ρ_h = sqrt(dx² + dy²),  ρ = |d|
//   θ = atan2(dy, dx),                  ∂θ/∂p = (−dy, dx, 0) / ρ_h²
//   φ = atan2(ρ_h, dz),                 ∂φ/∂p = (dx·dz/ρ_h, dy·dz/ρ_h, −ρ_h) / ρ²
//   u(θ, φ) = (sinφ cosθ, sinφ sinθ, cosφ)   (the AoA paper's eq. 5 misprints u_z as cos θ)
// ∂h/∂s = −∂h/∂p for the sensor position s. Azimuth is undefined straight above or below the sensor (ρ_h =
// 0): valid = false there.
#pragma once

#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/measurement_model.hpp"

namespace rtls::models {

struct AoaPrediction {
  Vec2 value = Vec2::Zero();  ///< (azimuth, elevation), rad
  Eigen::Matrix<double, 2, 3> jacobian = Eigen::Matrix<double, 2, 3>::Zero();
  bool valid = false;
};

inline Vec3 aoa_direction(double azimuth, double elevation) {
  const double s = std::sin(elevation);
  return {s * std::cos(azimuth), s * std::sin(azimuth), std::cos(elevation)};
}

inline AoaPrediction predict_aoa(const Vec3& p, const Vec3& sensor) {
  const Vec3 d = p - sensor;
  const double rh2 = d.x() * d.x() + d.y() * d.y();
  const double rh = std::sqrt(rh2);
  const double r2 = rh2 + d.z() * d.z();
  AoaPrediction out;
  out.value = {std::atan2(d.y(), d.x()), std::atan2(rh, d.z())};
  if (rh < 1e-9) return out;
  out.jacobian.row(0) << -d.y() / rh2, d.x() / rh2, 0.0;
  out.jacobian.row(1) << d.x() * d.z() / (rh * r2), d.y() * d.z() / (rh * r2), -rh / r2;
  out.valid = true;
  return out;
}

template <>
struct Model<AoaMeas> {
  static constexpr std::array<bool, 2> kAngle{true, false};  // azimuth wraps; elevation is in [0, π]
  static constexpr int kRows = 2, kAnchors = 1;
  static constexpr const char* kUnknownAnchor = "aoa refers to an unknown sensor";
  static std::array<int, 1> anchors(const AoaMeas& m) { return {m.sensor}; }
  static VecN<2> value(const AoaMeas& m) { return {m.azimuth, m.elevation}; }
  static Prediction<2, 1> predict(const AoaMeas&, const std::array<Vec3, 1>& a, const Vec3& p) {
    const AoaPrediction r = predict_aoa(p, a[0]);
    Prediction<2, 1> out;
    out.value = r.value;
    out.tag = r.jacobian;
    out.anchor[0] = -r.jacobian;
    out.valid = r.valid;
    return out;
  }
  static double default_sigma(const NoiseModel& n) { return n.aoa_sigma; }
  static const char* check(const AoaMeas& m) {
    if (!std::isfinite(m.azimuth) || !std::isfinite(m.elevation)) return "aoa angle is not finite";
    if (m.elevation < 0.0 || m.elevation > kPi)
      return "aoa elevation outside [0, pi] (it is measured from +Z)";
    return nullptr;
  }
  static bool possible(const AoaMeas&, const std::array<Vec3, 1>&) { return true; }
  static VecN<2> range_bias(int) { return VecN<2>::Zero(); }
};

}  // namespace rtls::models
