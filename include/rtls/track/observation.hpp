// Scalar observations: the rows the EKF and UKF update with. An epoch's measurements of every kind
// (an AoA gives an azimuth and an elevation row) become a bounded list of rows, each knowing how to
// predict itself at a position with its kind's model (models/kinds.hpp).
#pragma once

#include <array>
#include <cstdint>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/models/measurement_model.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/solve/options.hpp"

namespace rtls::track {

struct ScalarObs {
  AnyMeasurement source;  ///< the measurement this row comes from
  int row = 0;            ///< which of its rows (AoA: 0 azimuth, 1 elevation)
  double z = 0.0;         ///< measured value (m or rad)
  double sigma = 0.0;     ///< effective 1σ after defaults and weights
  /// The anchors it involves (−1 = none) and how a range bias of each enters the row (anchor_bias.hpp).
  std::array<int, models::kMaxAnchorsPerMeasurement> anchors{-1, -1};
  std::array<double, models::kMaxAnchorsPerMeasurement> bias{0.0, 0.0};
  int meas = -1;          ///< index of the measurement in the epoch (row order of MeasurementKinds)
  bool is_angle = false;  ///< innovations wrap into (−π, π]
  bool angle() const { return is_angle; }
};

/// Prediction of one row at p: value and ∂h/∂p. Angles are returned unwrapped; use innovation().
models::ScalarPrediction predict_obs(const ScalarObs& o, const AnchorSet& anchors, const Vec3& p);
/// Values of one row at n positions (the UKF's sigma points), the measurement's anchors looked up
/// once; false if the model is undefined at any of them.
bool predict_values(const ScalarObs& o, const AnchorSet& anchors, const Vec3* p, int n, double* out);
/// z − h, wrapped into (−π, π] for angles.
double innovation(const ScalarObs& o, double predicted);
/// A row's identity across epochs (never 0): its kind, anchors and which of its rows. What the
/// learners that follow a row from epoch to epoch key on (adaptive_noise, honest_covariance).
uint32_t row_identity(const ScalarObs& o);

struct ObsList {
  std::array<ScalarObs, kMaxRows> rows{};
  int n = 0;
  int impossible = 0;   ///< dropped by a physical bound (|ddiff| ≥ baseline, range ≤ 0, non-finite)
  int zero_weight = 0;  ///< dropped because their weight was 0
};

/// Per-measurement weight hook (the NLOS layer's class or weight) for the filter updates (the one-shot
/// (re-)initialisation uses the measurements' own weights only): called with the measurement
/// index (row order of MeasurementKinds); the result multiplies the measurement's own weight, so
/// σ_eff = σ / sqrt(w_meas · w_hook). Null = 1.
using WeightHook = double (*)(const Epoch& epoch, int meas, void* context);

/// Builds the rows of an epoch. Sigma 0 takes noise's default for the kind.
void collect_observations(const Epoch& epoch, const AnchorSet& anchors, const NoiseModel& noise, ObsList& out,
                          WeightHook hook = nullptr, void* hook_context = nullptr);

}  // namespace rtls::track
