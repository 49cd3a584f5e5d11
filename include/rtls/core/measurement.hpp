// Measurement records as the solvers see them: anchors by index into an AnchorSet, values in SI units.
// A sigma of 0 means "not given": the solver then uses its NoiseModel default for that kind.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls {

/// Range (TOA / two-way ranging) to one anchor: range = |p − anchor| + noise.
struct RangeMeas {
  int anchor = -1;
  double range = 0.0;     ///< m
  double sigma = 0.0;     ///< m, 1σ; 0 = default
  double weight = 1.0;    ///< extra information weight (NLOS mitigation hook): σ_eff = σ / sqrt(weight)
  double quality = kNaN;  ///< optional receiver quality indicator, carried through
};

/// Range difference (TDOA) between anchors A and B: ddiff = |p − B| − |p − A| + noise
/// (the UTIL / Crazyflie convention; A is the reference of the pair).
struct TdoaMeas {
  int anchor_a = -1;
  int anchor_b = -1;
  double ddiff = 0.0;  ///< m
  double sigma = 0.0;  ///< m, 1σ of the difference itself; 0 = default
  double weight = 1.0;
  double quality = kNaN;
};

/// Angle of arrival at a location sensor. Azimuth θ in the XY plane from +X (towards +Y); elevation φ
/// from +Z (a polar angle: 0 = straight up, π/2 = horizontal). Direction u = (sinφcosθ, sinφsinθ, cosφ).
struct AoaMeas {
  int sensor = -1;
  double azimuth = 0.0;    ///< rad
  double elevation = 0.0;  ///< rad, from +Z
  double sigma = 0.0;      ///< rad, 1σ of each angle; 0 = default
  double weight = 1.0;
  double quality = kNaN;
};

/// Non-owning view of one epoch's measurements; what every solver takes.
struct MeasurementView {
  std::span<const RangeMeas> ranges;
  std::span<const TdoaMeas> tdoas;
  std::span<const AoaMeas> aoas;

  int count() const { return static_cast<int>(ranges.size() + tdoas.size() + aoas.size()); }
  /// Scalar rows in a stacked system (an AoA is two rows).
  int rows() const { return static_cast<int>(ranges.size() + tdoas.size() + 2 * aoas.size()); }
};

/// Measurements of one tag that belong to one position fix (one blink or one ranging round).
struct Epoch {
  double t = 0.0;  ///< s
  std::string tag;
  std::vector<RangeMeas> ranges;
  std::vector<TdoaMeas> tdoas;
  std::vector<AoaMeas> aoas;

  MeasurementView view() const { return {ranges, tdoas, aoas}; }
  int count() const { return view().count(); }
  void clear() {
    ranges.clear();
    tdoas.clear();
    aoas.clear();
  }
};

}  // namespace rtls
