// An assembled blink → range differences against a reference anchor:
//   ddiff(ref, B) = c·(t_B − t_ref) = |p − B| − |p − ref|   (the UTIL / Crazyflie sign, docs/conventions.md)
// The preferred reference may have missed the blink; then the anchor with the earliest arrival (the
// nearest, usually the strongest signal) serves, if allowed.
#pragma once

#include <span>

#include "rtls/core/constants.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/ranging/blink_assembly.hpp"

namespace rtls::ranging {

struct BlinkTdoaOptions {
  int reference = 0;  ///< preferred reference anchor (index into the AnchorSet)
  bool fallback_to_earliest = true;
  double speed_of_light = kSpeedOfLightVacuum;
  double sigma = 0.0;  ///< m, 1σ written to each difference (0 = solver default)
};

struct BlinkTdoa {
  int reference = -1;     ///< anchor used as reference; −1 = none (preferred missing, no fallback)
  bool fallback = false;  ///< the preferred reference was missing
  int count = 0;          ///< differences written
};

/// Writes up to out.size() differences (count − 1 for a complete blink) into `out`.
BlinkTdoa blink_to_tdoa(const AssembledBlink& blink, const BlinkTdoaOptions& options,
                        std::span<TdoaMeas> out);

}  // namespace rtls::ranging
