#include "rtls/ranging/twr_range.hpp"

namespace rtls::ranging {

std::string_view twr_range_status_name(TwrRangeStatus status) {
  switch (status) {
    case TwrRangeStatus::kOk:
      return "ok";
    case TwrRangeStatus::kNegativeInterval:
      return "negative interval";
    case TwrRangeStatus::kIntervalTooLong:
      return "interval too long";
    case TwrRangeStatus::kRangeOutOfBounds:
      return "range out of bounds";
  }
  return "?";
}

TwrRange range_from_timestamps(TwrMethod method, const TwrTimestamps& ts, AntennaDelays initiator,
                               AntennaDelays responder, const TwrRangeOptions& o) {
  TwrRange r;
  r.intervals = intervals_from_timestamps(ts, initiator, responder);
  const TwrIntervals& m = r.intervals;
  const bool ds = method == TwrMethod::kSds || method == TwrMethod::kAltDs;
  const bool ads = method == TwrMethod::kAds;
  // ADS's round_b is 2T (may be ~0 or slightly negative with noise at short range); it is checked
  // through the range bounds instead.
  const double used[4] = {m.round_a, m.reply_b, m.round_b, m.reply_a};
  for (int i = 0; i < (ds ? 4 : 2); ++i) {
    const double v = used[i];
    if (!(v > 0.0)) {
      r.status = TwrRangeStatus::kNegativeInterval;
      return r;
    }
    if (v > o.max_interval) {
      r.status = TwrRangeStatus::kIntervalTooLong;
      return r;
    }
  }
  if (ads && m.round_b > o.max_interval) {
    r.status = TwrRangeStatus::kIntervalTooLong;
    return r;
  }
  r.tof = time_of_flight(method, m);
  r.range = r.tof * o.speed_of_light;
  if (!(r.range >= o.min_range && r.range <= o.max_range)) r.status = TwrRangeStatus::kRangeOutOfBounds;
  return r;
}

}  // namespace rtls::ranging
