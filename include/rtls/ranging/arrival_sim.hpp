// Simulated raw arrival streams for infrastructure TDOA (the counterpart of twr_exchange.hpp): the
// reference anchor broadcasts sync packets, static tags blink, every anchor stamps what it receives
// with its own drifting, offset 40-bit clock (plus Gaussian RX noise and its antenna delay); packets
// can be lost and delivered out of order. The output is what io::read_arrival_log yields from a log.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/ranging/tdoa_pipeline.hpp"

namespace rtls::ranging {

/// Anchor clock: local(t) = offset + (1 + drift)·t, seconds.
struct AnchorClock {
  double offset = 0.0;
  double drift = 0.0;
};

struct ArrivalSimOptions {
  int reference = 0;           ///< sync sender
  double duration = 10.0;      ///< s
  double sync_period = 0.1;    ///< s
  double blink_period = 0.05;  ///< s per tag; tag k blinks 11 ms·k after tag 0
  double rx_noise = 100e-12;   ///< s, 1σ of every RX stamp (TX stamps are exact)
  double loss = 0.0;           ///< probability that one reception is lost
  double latency = 0.0;        ///< s, delivery delay uniform in [0, latency): shuffles the order
  bool common_clock = false;   ///< wired: every anchor stamps with clock 0
  double speed_of_light = kSpeedOfLightVacuum;
  uint64_t seed = 1;
};

/// Events in delivery order. Blink `source` = index into `tags`.
std::vector<RawArrival> simulate_arrivals(const AnchorSet& anchors, std::span<const AnchorClock> clocks,
                                          std::span<const Vec3> tags, const ArrivalSimOptions& options);

/// Clocks with drifts uniform in ±max_drift and offsets uniform over one 40-bit wrap.
std::vector<AnchorClock> random_clocks(int anchors, double max_drift, uint64_t seed);

}  // namespace rtls::ranging
