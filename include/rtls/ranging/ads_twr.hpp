// Auto-acknowledged double-sided TWR (eq. 3.7/3.8): A answers the response with an immediate
// hardware acknowledgement, so round_b = 2T and T = (round_a − reply_b + round_b)/4. Not available on
// DW1000-class radios; simulation only.
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging {

constexpr double ads_twr_tof(const TwrIntervals& m) { return 0.25 * (m.round_a - m.reply_b + m.round_b); }

}  // namespace rtls::ranging
