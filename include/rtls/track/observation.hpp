// Scalar observations: the rows the EKF and UKF update with. An epoch's ranges, TDOAs and AoAs
// (an AoA gives an azimuth and an elevation row) become a bounded list of rows, each knowing how to
// predict itself at a position with the existing models' Jacobians (models/*_model.hpp).
#pragma once

#include <array>
#include <cstdint>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/solve/options.hpp"

namespace rtls::track {

enum class ObsKind : uint8_t { kRange, kTdoa, kAzimuth, kElevation };

struct ScalarObs {
  ObsKind kind = ObsKind::kRange;
  double z = 0.0;      ///< measured value (m or rad)
  double sigma = 0.0;  ///< effective 1σ after defaults and weights
  int anchor_a = -1;   ///< range: the anchor; TDOA: reference A; AoA: the sensor
  int anchor_b = -1;   ///< TDOA only
  int meas = -1;       ///< index of the measurement in the epoch (ranges, then TDOAs, then AoAs)
  bool angle() const { return kind == ObsKind::kAzimuth || kind == ObsKind::kElevation; }
};

/// Prediction of one row at p: value and ∂h/∂p. Angles are returned unwrapped; use innovation().
models::ScalarPrediction predict_obs(const ScalarObs& o, const AnchorSet& anchors, const Vec3& p);
/// z − h, wrapped into (−π, π] for angles.
double innovation(const ScalarObs& o, double predicted);

struct ObsList {
  std::array<ScalarObs, kMaxRows> rows{};
  int n = 0;
  int impossible = 0;   ///< dropped by a physical bound (|ddiff| ≥ baseline, range ≤ 0, non-finite)
  int zero_weight = 0;  ///< dropped because their weight was 0
};

/// Per-measurement weight hook (the NLOS layer's class or weight) for the filter updates (the one-shot
/// (re-)initialisation uses the measurements' own weights only): called with the measurement
/// index (ranges, then TDOAs, then AoAs); the result multiplies the measurement's own weight, so
/// σ_eff = σ / sqrt(w_meas · w_hook). Null = 1.
using WeightHook = double (*)(const Epoch& epoch, int meas, void* context);

/// Builds the rows of an epoch. Sigma 0 takes noise's default for the kind.
void collect_observations(const Epoch& epoch, const AnchorSet& anchors, const NoiseModel& noise, ObsList& out,
                          WeightHook hook = nullptr, void* hook_context = nullptr);

}  // namespace rtls::track
