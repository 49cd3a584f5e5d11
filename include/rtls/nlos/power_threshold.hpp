// The conventional identification (nlos-identification.md §2, DW1000 User Manual): the difference
// RX − FP of the received and first-path power levels is small when the first path carries most of
// the energy. LOS below 6 dB, NLOS above 10 dB; the dissertation leaves 6–10 dB undecided, and its
// multipath data sit mostly around the threshold, so a three-class rule calls that band MP. The
// baseline every learned classifier is compared with.
#pragma once

#include "rtls/nlos/channel_class.hpp"

namespace rtls::nlos {

struct PowerThreshold {
  double los_below = 6.0;    ///< dB: LOS if RX − FP is below
  double nlos_above = 10.0;  ///< dB: NLOS if above (three classes); MP in between
};

/// Binary: LOS iff diff < los_below (NaN → NLOS: a reading without levels is not trusted).
ChannelClass classify_binary(const PowerThreshold& t, double power_diff);
/// Three classes: < los_below LOS, > nlos_above NLOS, otherwise MP (NaN → NLOS).
ChannelClass classify_three(const PowerThreshold& t, double power_diff);

}  // namespace rtls::nlos
