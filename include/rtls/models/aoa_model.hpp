// AoA measurement model: azimuth θ and elevation φ (polar angle from +Z) of the tag seen from a sensor.
//   d = p − s,  ρ_h = sqrt(dx² + dy²),  ρ = |d|
//   θ = atan2(dy, dx),                  ∂θ/∂p = (−dy, dx, 0) / ρ_h²
//   φ = atan2(ρ_h, dz),                 ∂φ/∂p = (dx·dz/ρ_h, dy·dz/ρ_h, −ρ_h) / ρ²
//   u(θ, φ) = (sinφ cosθ, sinφ sinθ, cosφ)   (the AoA paper's eq. 5 misprints u_z as cos θ)
// Azimuth is undefined straight above or below the sensor (ρ_h = 0): valid = false there.
#pragma once

#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/core/types.hpp"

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

/// Wraps an angle difference into (−π, π].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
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

}  // namespace rtls::models
