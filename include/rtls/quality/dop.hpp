// Dilution of precision: the CRLB of a measurement set for unit noise, i.e. geometry only.
//
//   P = F⁻¹ computed with σ = 1 for every measurement (weights ignored):
//     ranges       σ = 1 m
//     TDOAs        σ = 1 m per arrival, each difference σ = √2 (so that, with the NoiseModel's
//                  kCorrelated model, Q = I + 11ᵀ for a common reference)
//     AoA angles   σ = angle_sigma rad (default 1 rad): a pure-AoA DOP is metres of position error per
//                  radian of angle noise, and it grows linearly with the distance to the sensors
//   PDOP = sqrt(tr P),  HDOP = sqrt(P_xx + P_yy),  VDOP = sqrt(P_zz)  (2D: VDOP = 0, PDOP = HDOP).
//   GDOP = sqrt(tr of the inverse over the whole estimated state). None of these sets has a clock term,
//   so GDOP = PDOP and TDOP = NaN. For TDOA the emission time has been removed by differencing; the
//   TDOA PDOP equals the PDOP of the same anchors as pseudoranges with an unknown emission time
//   (pseudorange_dop), whose GDOP additionally contains TDOP.
//   Hybrid sets: the DOP is the bound for 1 m of distance noise and angle_sigma rad of angle noise;
//   set angle_sigma to σ_angle / σ_distance of the system for a meaningful hybrid DOP.
#pragma once

#include "rtls/quality/crlb.hpp"

namespace rtls::quality {

struct DopUnits {
  double angle_sigma = 1.0;  ///< rad of angle noise per unit DOP (see above)
  TdoaNoise tdoa_noise = TdoaNoise::kCorrelated;
};

struct Dop {
  CrlbStatus status = CrlbStatus::kInvalidInput;
  double gdop = kNaN;
  double pdop = kNaN;
  double hdop = kNaN;
  double vdop = kNaN;
  double tdop = kNaN;  ///< only where a clock term is estimated (pseudorange_dop); else NaN
  bool ok() const { return status == CrlbStatus::kOk; }
};

/// DOP of the set m at p (sigmas and weights of m are replaced by the unit noise above).
/// Degenerate geometry: status kDegenerate and every DOP = +∞ (tdop stays NaN where not defined).
Dop dop(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, int dims = 3,
        const DopUnits& units = {});

/// DOPs of the same quantities from a bound already computed with unit noise.
Dop dop_from_crlb(const Crlb& unit_bound);

/// GNSS-style DOP: every range of m.ranges used as a pseudorange ρ_i = |p − a_i| + b with a common
/// unknown offset b (emission time × c). Rows H_i = [u_iᵀ, 1], P = (HᵀH)⁻¹ over (x, y, z, b)
/// ((x, y, b) in 2D); GDOP = sqrt(tr P), TDOP = sqrt(P_bb). m.tdoas and m.aoas are ignored.
Dop pseudorange_dop(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, int dims = 3);

}  // namespace rtls::quality
