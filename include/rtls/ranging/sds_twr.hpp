// Symmetric double-sided TWR (eq. 3.3/3.4): T = ¼·[(round_a − reply_a) + (round_b − reply_b)].
// Cancels clock drift only for equal reply times; otherwise keeps ¼(e_A − e_B)(reply_b − reply_a).
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

constexpr double sds_twr_tof(const TwrIntervals& m) {
  return 0.25 * ((m.round_a - m.reply_a) + (m.round_b - m.reply_b));
}

}  // namespace rtls::ranging
