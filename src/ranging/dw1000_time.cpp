#include "rtls/ranging/dw1000_time.hpp"

#include <cmath>

namespace rtls::ranging {

int64_t seconds_to_ticks(double seconds) { return std::llround(seconds * kDwTickHz); }

}  // namespace rtls::ranging
