// Time plausibility of one tag's stream. A measurement time comes from a device or a gateway and may
// be garbage (1e308, a clock ten years ahead) or jump for real (a gateway reboots and counts from 0,
// a replay starts over). One bad time must not poison the tag — everything after it would be "late" —
// and a real jump must not freeze it for ever, so a jump beyond max_jump is held as implausible until
// it has repeated `confirm` times, each newer, on a consistent new timeline; then the tag's clock is
// re-anchored there (its assembly and filter state restart). Pure and per tag: one TimeLine lives with the
// tag.
#pragma once

#include <cmath>
#include <limits>

namespace rtls::engine {

struct TimeGuardOptions {
  double max_jump = 300.0;  ///< s; a time further than this from the tag's last one is suspect
  int confirm = 3;          ///< suspect times on one new timeline that re-anchor the tag
};

struct TimeLine {
  double last = std::numeric_limits<double>::quiet_NaN();       ///< latest accepted time
  double candidate = std::numeric_limits<double>::quiet_NaN();  ///< the suspected new timeline
  int votes = 0;
};

enum class TimeVerdict {
  kOk,           ///< plausible: use it
  kImplausible,  ///< held back: counted and dropped
  kReanchored,   ///< the tag's clock moved to this timeline: reset its state, then use it
};

inline TimeVerdict check_time(TimeLine& line, double t, const TimeGuardOptions& o) {
  if (!std::isfinite(line.last)) {
    line.last = t;
    return TimeVerdict::kOk;
  }
  if (std::abs(t - line.last) <= o.max_jump) {
    line.last = std::max(line.last, t);
    line.votes = 0;
    return TimeVerdict::kOk;
  }
  if (line.votes > 0 && std::abs(t - line.candidate) <= o.max_jump) {
    // Only a newer time confirms: the parts of one bad round share its time and prove nothing.
    if (!(t > line.candidate)) return TimeVerdict::kImplausible;
    line.candidate = t;
    if (++line.votes >= o.confirm) {
      line.last = line.candidate;
      line.votes = 0;
      return TimeVerdict::kReanchored;
    }
    return TimeVerdict::kImplausible;
  }
  line.candidate = t;
  line.votes = 1;
  if (o.confirm <= 1) {
    line.last = t;
    line.votes = 0;
    return TimeVerdict::kReanchored;
  }
  return TimeVerdict::kImplausible;
}

}  // namespace rtls::engine
