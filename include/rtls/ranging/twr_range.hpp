// One raw TWR log record → one range: the intervals from the raw timestamps (antenna delays of both
// devices removed), the method's ToF formula, and the checks a real log needs before a range may leave
// this layer (an interval that is negative or implausibly long means a mismatched or corrupted record;
// a range far outside [min_range, max_range] means a wrong frame pairing).
#pragma once

#include <cstdint>
#include <string_view>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/twr_intervals.hpp"
#include "rtls/ranging/twr_timestamps.hpp"

namespace rtls::ranging {

struct TwrRangeOptions {
  double speed_of_light = kSpeedOfLightVacuum;
  double max_interval = 0.1;  ///< s; longer rounds/replies are rejected (frames of different exchanges)
  double min_range = -1.0;    ///< m; noise makes very short ranges slightly negative, so allow a little
  double max_range = 1000.0;  ///< m
};

enum class TwrRangeStatus : uint8_t {
  kOk,
  kNegativeInterval,  ///< a round or reply interval is ≤ 0
  kIntervalTooLong,   ///< an interval exceeds max_interval
  kRangeOutOfBounds,  ///< range outside [min_range, max_range]
};
std::string_view twr_range_status_name(TwrRangeStatus status);

struct TwrRange {
  TwrRangeStatus status = TwrRangeStatus::kOk;
  double tof = 0.0;    ///< s
  double range = 0.0;  ///< m
  TwrIntervals intervals;
};

TwrRange range_from_timestamps(TwrMethod method, const TwrTimestamps& ts, AntennaDelays initiator,
                               AntennaDelays responder, const TwrRangeOptions& options = {});

}  // namespace rtls::ranging
