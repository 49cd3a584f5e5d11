// The measurement noise the models assume where a measurement carries no sigma of its own. It is part
// of the measurement model, so it lives here, below the solvers and the quality layer that use it.
#pragma once

#include <cmath>

#include "rtls/core/constants.hpp"

namespace rtls {

/// How the differences of one epoch are correlated. Infrastructure TDOA (anchors timestamp one blink)
/// shares each anchor's arrival noise between the pairs that use it: Q = D·diag(σ_arr²)·Dᵀ, which for a
/// common reference is σ_arr²(I + 11ᵀ). Independent is right when every difference comes from its own
/// event (e.g. tag-side TDoA2/3 samples grouped by a time window).
enum class TdoaNoise { kCorrelated, kIndependent };

/// Per-kind default 1σ used where a measurement has sigma = 0.
struct NoiseModel {
  double range_sigma = 0.10;        ///< m
  double tdoa_sigma = 0.10;         ///< m, of one difference
  double aoa_sigma = deg2rad(1.0);  ///< rad, of each angle
  double height_sigma = 0.5;        ///< m, a tag barometer referred to a site barometer
  TdoaNoise tdoa_noise = TdoaNoise::kCorrelated;

  /// The unit noise DOP is defined for: 1 m per range, per TDOA arrival (a difference √2 m) and per
  /// height, the given angle noise for angles.
  static NoiseModel unit(double angle_sigma) {
    NoiseModel n;
    n.range_sigma = 1.0;
    n.tdoa_sigma = std::sqrt(2.0);
    n.aoa_sigma = angle_sigma;
    n.height_sigma = 1.0;
    return n;
  }
};

}  // namespace rtls
