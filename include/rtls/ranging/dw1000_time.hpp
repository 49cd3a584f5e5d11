// DW1000-style device time: a 40-bit counter of 1/(128·499.2 MHz) ≈ 15.65 ps ticks that wraps every
// 2^40 ticks ≈ 17.21 s. Raw timestamps stay integers until an interval is formed; an interval is the
// wrap-around difference of two timestamps, valid while the true interval is shorter than half a wrap
// (≈ 8.6 s). Conversion to seconds and metres happens only here (docs/conventions.md).
#pragma once

#include <cstdint>

#include "rtls/core/constants.hpp"

namespace rtls::ranging {

/// Counter frequency of the DW1000 system clock: 128 × 499.2 MHz = 63.8976 GHz.
inline constexpr double kDwTickHz = 128.0 * 499.2e6;
/// One tick ≈ 15.65 ps (≈ 4.69 mm of radio path in vacuum).
inline constexpr double kDwTick = 1.0 / kDwTickHz;
inline constexpr int kDwTimestampBits = 40;
/// Ticks per wrap of the 40-bit counter.
inline constexpr uint64_t kDwWrap = uint64_t{1} << kDwTimestampBits;
inline constexpr uint64_t kDwMask = kDwWrap - 1;
/// Seconds per wrap (≈ 17.2075 s).
inline constexpr double kDwWrapSeconds = static_cast<double>(kDwWrap) * kDwTick;

/// Whether a raw value fits the 40-bit timestamp register.
constexpr bool is_dw_timestamp(uint64_t raw) { return raw <= kDwMask; }

/// Reduces any tick count to the 40-bit register (what the device would report).
constexpr uint64_t dw_wrap(uint64_t ticks) { return ticks & kDwMask; }
constexpr uint64_t dw_wrap(int64_t ticks) { return static_cast<uint64_t>(ticks) & kDwMask; }

/// Signed interval later − earlier in ticks, taking one wrap of the 40-bit counter into account.
/// The result lies in [−2^39, 2^39): the nearest interpretation.
constexpr int64_t dw_diff(uint64_t later, uint64_t earlier) {
  const uint64_t d = (later - earlier) & kDwMask;
  return d >= (kDwWrap >> 1) ? static_cast<int64_t>(d) - static_cast<int64_t>(kDwWrap)
                             : static_cast<int64_t>(d);
}

/// Non-negative forward interval later − earlier (for a round or reply interval that is known to be
/// positive and shorter than one wrap).
constexpr uint64_t dw_forward(uint64_t later, uint64_t earlier) { return (later - earlier) & kDwMask; }

constexpr double ticks_to_seconds(int64_t ticks) { return static_cast<double>(ticks) * kDwTick; }
constexpr double ticks_to_seconds(uint64_t ticks) { return static_cast<double>(ticks) * kDwTick; }
/// Seconds → ticks, rounded to the nearest tick.
int64_t seconds_to_ticks(double seconds);

/// Distance travelled in `seconds` at `speed` (vacuum c by default; kSpeedOfLightAir for the
/// Bielefeld experiments).
constexpr double time_to_metres(double seconds, double speed = kSpeedOfLightVacuum) {
  return seconds * speed;
}
constexpr double metres_to_time(double metres, double speed = kSpeedOfLightVacuum) { return metres / speed; }

/// Extends a stream of 40-bit timestamps of one clock to a 64-bit tick count. Each value is placed at
/// the nearest interpretation to the last forward value (so late, out-of-order values within half a
/// wrap are unwrapped correctly); gaps longer than half a wrap (≈ 8.6 s) cannot be told from a
/// backward jump, so a caller that may see such gaps must reset().
class Unwrapper {
 public:
  /// 64-bit tick count of `raw` (a 40-bit value).
  int64_t unwrap(uint64_t raw) {
    if (!started_) {
      started_ = true;
      last_raw_ = raw;
      last_ = static_cast<int64_t>(raw);
      return last_;
    }
    const int64_t d = dw_diff(raw, last_raw_);
    const int64_t value = last_ + d;
    if (d > 0) {
      last_raw_ = raw;
      last_ = value;
    }
    return value;
  }
  void reset() { started_ = false; }
  bool started() const { return started_; }

 private:
  bool started_ = false;
  uint64_t last_raw_ = 0;
  int64_t last_ = 0;
};

}  // namespace rtls::ranging
