// Antenna-delay (range-bias) calibration from ranges between devices at known distances.
//
// A device's delay δ (s) is the value it would program into both its TX and RX delay registers
// (AntennaDelays::symmetric, Anchor::antenna_delay). Uncorrected delays lengthen every range between
// devices i and j by c·(δ_i + δ_j) (twr_timestamps.hpp), so each observation gives one linear equation
//   r_measured − d_true = c·δ_i + c·δ_j + noise,
// solved by least squares over all observations. A single pair only determines δ_i + δ_j; three
// devices with ranges on a triangle (any odd cycle) determine every δ. Devices whose delay is known
// (e.g. a reference tag) can be fixed, which also removes the pair ambiguity.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "rtls/core/constants.hpp"

namespace rtls::ranging {

struct DelayObservation {
  int device_i = -1;
  int device_j = -1;
  double measured_range = 0.0;  ///< m, computed with zero antenna delays
  double true_distance = 0.0;   ///< m
};

enum class DelayFitStatus : uint8_t {
  kOk,
  kTooFewObservations,  ///< fewer observations than unknown delays
  kUnobservable,        ///< the observation graph does not determine every delay (e.g. one pair only)
  kInvalidInput,        ///< device index out of range, i == j, or a non-finite value
};

struct AntennaDelayFit {
  DelayFitStatus status = DelayFitStatus::kInvalidInput;
  std::vector<double> delay;   ///< s per device (fixed devices keep their given value)
  std::vector<double> sigma;   ///< s, 1σ per device (0 for fixed devices)
  Eigen::MatrixXd covariance;  ///< s², over all devices (rows/cols of fixed devices are 0)
  double residual_rms = 0.0;   ///< m, after the fit
  double range_sigma = 0.0;    ///< m, the 1σ used: the given one, else estimated from the residuals
  int observations = 0;
  int dof = 0;  ///< observations − free delays
};

struct DelayFitOptions {
  double speed_of_light = kSpeedOfLightVacuum;
  /// Known 1σ of one range (m); 0 = estimate from the residuals (needs dof > 0).
  double range_sigma = 0.0;
  /// Devices with a known delay: (index, delay in s).
  std::span<const std::pair<int, double>> fixed = {};
};

AntennaDelayFit calibrate_antenna_delays(std::span<const DelayObservation> observations, int devices,
                                         const DelayFitOptions& options = {});

/// Combined bias of one pair from repeated ranges at a known distance: the mean of r − d (m) and the
/// standard error of that mean (m). δ_i + δ_j = bias / c.
struct PairBias {
  double bias = 0.0;
  double standard_error = 0.0;
  int n = 0;
};
PairBias pair_bias(std::span<const double> measured_ranges, double true_distance);

std::string_view delay_fit_status_name(DelayFitStatus status);

}  // namespace rtls::ranging
