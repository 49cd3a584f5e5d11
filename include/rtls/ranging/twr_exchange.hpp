// Simulation of the actual TWR message exchange between two devices with drifting, offset clocks:
// the frames are scheduled in true time, each device stamps them with its own 40-bit tick counter
// (offset, drift, Gaussian timestamp noise, rounding to ticks, wrap-around), and the estimate is formed
// from those raw timestamps exactly as from a real log (twr_timestamps.hpp + the method's formula).
//
// Clock of a device: local(t) = offset + (1 + drift)·t, so a true interval τ reads (1 + drift)·τ.
// Reply times are true durations between antenna events (plus Gaussian jitter). TEEM's ξ is injected
// as eq. (3.14) defines it: the round a device closes reads ξ·t_round long while its reply intervals
// stay unaffected (implemented as a step of ξ·t_round in that device's time base at the closing
// reception). ADS: A's acknowledgement leaves at the response's arrival (round_b = 2T) and its
// processing time t_ack enters only as ξ_BAB·t_ack (eq. 3.22).
#pragma once

#include <cstdint>
#include <random>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/twr_intervals.hpp"
#include "rtls/ranging/twr_timestamps.hpp"

namespace rtls::ranging {

struct DeviceClock {
  uint64_t offset_ticks = 0;  ///< counter value at t = 0 (any value; wraps)
  double drift = 0.0;         ///< fraction: a true τ reads (1 + drift)·τ
};

struct TwrDevice {
  DeviceClock clock;
  AntennaDelays delays;  ///< true antenna delays of the device
};

struct ExchangeConfig {
  TwrMethod method = TwrMethod::kAltDs;
  double distance = 0.0;  ///< m, true antenna-to-antenna distance
  double speed_of_light = kSpeedOfLightVacuum;
  double reply_a = 0.0;          ///< s, A's reply delay (DS methods)
  double reply_b = 0.0;          ///< s, B's reply delay
  double reply_jitter = 0.0;     ///< s, 1σ of each reply delay
  double xi_aba = 0.0;           ///< TEEM relative delay error of A's round
  double xi_bab = 0.0;           ///< TEEM relative delay error of B's round
  double t_ack = 0.0;            ///< s, ADS acknowledgement processing time
  double timestamp_noise = 0.0;  ///< s, 1σ of every timestamp (before rounding to ticks)
};

/// Raw timestamps of one exchange starting at true time t_start (the poll leaves A's antenna).
TwrTimestamps simulate_exchange(const ExchangeConfig& config, const TwrDevice& a, const TwrDevice& b,
                                double t_start, std::mt19937_64& rng);

/// ToF estimate from raw timestamps with the antenna delays the processing assumes.
double estimate_tof(TwrMethod method, const TwrTimestamps& ts, AntennaDelays a, AntennaDelays b);

/// Monte Carlo over exchanges: every trial draws new clock offsets (uniform over the 40-bit range, so
/// wraps occur) and a start time in [0, 1) s; drifts and antenna delays are fixed and the processing
/// knows the delays. Errors are estimate − truth.
struct TwrMonteCarlo {
  int trials = 0;
  double mean_tof_error = 0.0;    ///< s
  double std_tof_error = 0.0;     ///< s (sample SD, n − 1)
  double mean_range_error = 0.0;  ///< m
  double std_range_error = 0.0;   ///< m
  double rmse_range = 0.0;        ///< m
};
TwrMonteCarlo run_twr_monte_carlo(const ExchangeConfig& config, double drift_a, double drift_b, int trials,
                                  uint64_t seed, AntennaDelays delays_a = {}, AntennaDelays delays_b = {});

}  // namespace rtls::ranging
