// Alternative double-sided TWR (Neirynck et al.; the DS-TWR of IEEE 802.15.4z; eq. 3.6):
//   T = (round_a·round_b − reply_a·reply_b) / (round_a + reply_a + round_b + reply_b).
// With exact intervals the numerator is 2T·S and the denominator 2S (S = 2T + reply_a + reply_b), so
// the formula is exact for any reply times; under clock drift alone the error is T·(e_A + e_B)/2.
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

constexpr double alt_ds_twr_tof(const TwrIntervals& m) {
  return (m.round_a * m.round_b - m.reply_a * m.reply_b) / (m.round_a + m.reply_a + m.round_b + m.reply_b);
}

}  // namespace rtls::ranging
