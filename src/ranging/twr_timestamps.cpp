#include "rtls/ranging/twr_timestamps.hpp"

#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::ranging {

TwrIntervals intervals_from_timestamps(const TwrTimestamps& ts, AntennaDelays a, AntennaDelays b) {
  TwrIntervals m;
  m.round_a = ticks_to_seconds(dw_diff(ts.resp_rx, ts.poll_tx)) - a.sum();
  m.reply_b = ticks_to_seconds(dw_diff(ts.resp_tx, ts.poll_rx)) + b.sum();
  m.reply_a = ticks_to_seconds(dw_diff(ts.final_tx, ts.resp_rx)) + a.sum();
  m.round_b = ticks_to_seconds(dw_diff(ts.final_rx, ts.resp_tx)) - b.sum();
  return m;
}

}  // namespace rtls::ranging
