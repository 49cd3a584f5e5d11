// Raw device timestamps of one TWR exchange and their conversion into the four intervals, with the
// antenna delays of both devices removed.
//
// A timestamp is taken at the chip, not at the antenna: a frame leaves the antenna tx_delay after its
// TX timestamp and reaches the chip rx_delay after it arrived at the antenna. The intervals between
// antenna events are therefore
//   round_a = (resp_rx − poll_tx) − (tx_A + rx_A)      reply_b = (resp_tx − poll_rx) + (tx_B + rx_B)
//   reply_a = (final_tx − resp_rx) + (tx_A + rx_A)     round_b = (final_rx − resp_tx) − (tx_B + rx_B)
// so an uncorrected delay pair biases every method's range by c·(tx_A + rx_A + tx_B + rx_B)/2.
// If a device already applies its delays in hardware (DW1000 TX_ANTD / RX_ANTD programmed), give 0.
#pragma once

#include <cstdint>

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

/// 40-bit raw timestamps in device ticks (dw1000_time.hpp). A stamps poll_tx, resp_rx, final_tx;
/// B stamps poll_rx, resp_tx, final_rx. SS-TWR leaves final_* unused.
struct TwrTimestamps {
  uint64_t poll_tx = 0;
  uint64_t poll_rx = 0;
  uint64_t resp_tx = 0;
  uint64_t resp_rx = 0;
  uint64_t final_tx = 0;
  uint64_t final_rx = 0;
};

/// Antenna delays of one device, seconds.
struct AntennaDelays {
  double tx = 0.0;
  double rx = 0.0;
  /// The DW1000 convention of one value in both registers (Anchor::antenna_delay).
  static constexpr AntennaDelays symmetric(double delay) { return {delay, delay}; }
  constexpr double sum() const { return tx + rx; }
};

/// The four intervals between antenna events (wrap-around aware). Each raw interval must be shorter
/// than half a wrap (≈ 8.6 s); negative raw intervals come out negative (the caller rejects them).
TwrIntervals intervals_from_timestamps(const TwrTimestamps& ts, AntennaDelays a, AntennaDelays b);

}  // namespace rtls::ranging
