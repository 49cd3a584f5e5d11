// One raw exchange → one range: antenna delays of both devices and the plausibility checks.
#include "rtls/ranging/twr_range.hpp"

#include <gtest/gtest.h>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::ranging {
namespace {

/// Drift-free exchange at distance d with 500 µs replies, stamps at the chip (delays δ_A, δ_B).
TwrTimestamps exchange(double d, double delay_a, double delay_b, double reply_b = 500e-6) {
  const double tof = d / kSpeedOfLightVacuum;
  const auto t = [](double s) { return dw_wrap(seconds_to_ticks(s)); };
  const double t0 = 1.0, t1 = t0 + tof, t2 = t1 + reply_b, t3 = t2 + tof, t4 = t3 + 500e-6, t5 = t4 + tof;
  return {t(t0 - delay_a), t(t1 + delay_b), t(t2 - delay_b),
          t(t3 + delay_a), t(t4 - delay_a), t(t5 + delay_b)};
}

TEST(TwrRange, BothAntennaDelaysAreRemoved) {
  const TwrTimestamps ts = exchange(7.5, 250e-9, 260e-9);
  for (const TwrMethod m : {TwrMethod::kSs, TwrMethod::kSds, TwrMethod::kAltDs}) {
    const TwrRange r =
        range_from_timestamps(m, ts, AntennaDelays::symmetric(250e-9), AntennaDelays::symmetric(260e-9));
    EXPECT_EQ(r.status, TwrRangeStatus::kOk);
    EXPECT_NEAR(r.range, 7.5, 0.005) << twr_method_name(m);  // tick rounding
    // Ignoring them lengthens the range by c·(δ_A + δ_B) = 152.9 m.
    EXPECT_NEAR(range_from_timestamps(m, ts, {}, {}).range - 7.5, kSpeedOfLightVacuum * 510e-9, 0.005);
  }
  // With c in air the same stamps read shorter by the ratio of the speeds.
  TwrRangeOptions air;
  air.speed_of_light = kSpeedOfLightAir;
  const TwrRange r = range_from_timestamps(TwrMethod::kAltDs, ts, AntennaDelays::symmetric(250e-9),
                                           AntennaDelays::symmetric(260e-9), air);
  EXPECT_NEAR(r.range, 7.5 * kSpeedOfLightAir / kSpeedOfLightVacuum, 0.005);
}

TEST(TwrRange, ImplausibleExchangesAreRejectedWithTheirReason) {
  const TwrTimestamps slow = exchange(5.0, 0, 0, 0.2);  // 200 ms reply: frames of different exchanges
  EXPECT_EQ(range_from_timestamps(TwrMethod::kSs, slow, {}, {}).status, TwrRangeStatus::kIntervalTooLong);
  TwrTimestamps swapped = exchange(5.0, 0, 0);
  std::swap(swapped.final_tx, swapped.resp_rx);
  EXPECT_EQ(range_from_timestamps(TwrMethod::kAltDs, swapped, {}, {}).status,
            TwrRangeStatus::kNegativeInterval);
  EXPECT_EQ(range_from_timestamps(TwrMethod::kSs, exchange(2000.0, 0, 0), {}, {}).status,
            TwrRangeStatus::kRangeOutOfBounds);
  EXPECT_EQ(twr_range_status_name(TwrRangeStatus::kIntervalTooLong), "interval too long");
}

}  // namespace
}  // namespace rtls::ranging
