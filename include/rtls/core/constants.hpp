// Physical constants and unit helpers. Every length in uwb-rtls is in metres, every time in seconds and
// every angle in radians at the API; conversions happen at the edges (CLI, file formats).
#pragma once

#include <numbers>

namespace rtls {

/// Speed of light in vacuum (m/s), exact by definition of the metre.
inline constexpr double kSpeedOfLightVacuum = 299'792'458.0;
/// Speed of light in air used by the Bielefeld dissertation for its experiments (m/s).
inline constexpr double kSpeedOfLightAir = 299'702'547.0;

inline constexpr double kPi = std::numbers::pi;

constexpr double deg2rad(double deg) { return deg * kPi / 180.0; }
constexpr double rad2deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace rtls
