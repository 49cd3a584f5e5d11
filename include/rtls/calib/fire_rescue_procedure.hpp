// The four-anchor auto-positioning procedure of Yang, Li, Pedrycz (2023), as written
// (tdoa-wls-crlb-autopositioning.md §2): anchor 1 (the air anchor, lifted by a ladder or drone) starts
// at (0, 0, h) above the frame origin; anchors 2 and 4 stand on brackets of known height h0 so that
// they form a right angle at the origin (2 on +Y, 4 on +X); anchor 3 is generated from 2 and 4:
//   A1 = (0, 0, h)
//   A2 = (0, y2, h0),  y2 = sqrt(d12² − (h − h0)²)
//   A4 = (x4, 0, h0),  x4 = sqrt(d14² − (h − h0)²)
//   A3 = (x4, y2, h0)       (not measured: the rectangle is assumed)
// The optional diagonal d24 is not used by the construction; it checks the right angle (the angle at
// the origin follows from the law of cosines) and the triangle 1–2–4.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"

namespace rtls::calib {

struct FireRescueInputs {
  double h = 0;    ///< m, height of the air anchor (known in advance: the paper does not measure it)
  double h0 = 0;   ///< m, bracket height of the ground anchors
  double d12 = 0;  ///< m, UWB distance anchor 1 ↔ anchor 2
  double d14 = 0;  ///< m, UWB distance anchor 1 ↔ anchor 4
  std::optional<double> d24;        ///< m, optional diagonal 2 ↔ 4 (a check)
  double max_squareness_deg = 2.0;  ///< |angle at the origin − 90°| above this is an error
};

struct FireRescueResult {
  bool ok = false;
  std::vector<std::string> errors;    ///< impossible inputs; each names the value and why
  std::vector<std::string> warnings;  ///< plausible but suspicious (no anchors are refused for these)
  AnchorSet anchors;                  ///< ids "1".."4"
  double y2 = 0, x4 = 0;              ///< m
  std::optional<double> angle_deg;    ///< angle 2–origin–4 implied by d24 (projections), degrees
};

/// Checks one distance typed by the operator: finite and > 0 (name is used in the message).
std::optional<std::string> check_distance(const std::string& name, double value);

/// Runs the checks and the construction. Errors: non-finite or non-positive values, h ≤ h0,
/// d12 or d14 not longer than h − h0 (the horizontal distance would be imaginary), d24 breaking the
/// triangle inequality of 1–2–4 or of 2–origin–4, the right angle off by more than max_squareness_deg.
FireRescueResult fire_rescue_procedure(const FireRescueInputs& in);

}  // namespace rtls::calib
