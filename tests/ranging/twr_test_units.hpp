// Units and the four TWR variants, shared by the TWR test files.
#pragma once

#include "rtls/ranging/twr_intervals.hpp"

namespace rtls::ranging::twr_test {

inline constexpr double kPpm = 1e-6, kUs = 1e-6, kMs = 1e-3, kNs = 1e-9, kPs = 1e-12;
inline constexpr TwrMethod kAll[] = {TwrMethod::kSs, TwrMethod::kSds, TwrMethod::kAltDs, TwrMethod::kAds};

}  // namespace rtls::ranging::twr_test
