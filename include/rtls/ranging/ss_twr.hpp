// Single-sided TWR (dissertation eq. 3.1/3.2): round_a = 2T + reply_b, so T = (round_a − reply_b)/2.
// Two messages; the error grows with reply_b as ½(e_A − e_B)·reply_b (eq. 3.16).
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

constexpr double ss_twr_tof(const TwrIntervals& m) { return 0.5 * (m.round_a - m.reply_b); }

}  // namespace rtls::ranging
