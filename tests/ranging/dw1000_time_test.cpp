#include "rtls/ranging/dw1000_time.hpp"

#include <gtest/gtest.h>

namespace rtls::ranging {
namespace {

TEST(Dw1000Time, TickAndWrapConstants) {
  EXPECT_NEAR(kDwTick, 15.650040064e-12, 1e-21);
  EXPECT_NEAR(kDwWrapSeconds, 17.2074, 1e-4);
  EXPECT_NEAR(time_to_metres(kDwTick), 4.69e-3, 0.01e-3);
  EXPECT_DOUBLE_EQ(time_to_metres(1e-9, kSpeedOfLightAir), 0.299702547);
  EXPECT_DOUBLE_EQ(metres_to_time(time_to_metres(3e-9)), 3e-9);
}

TEST(Dw1000Time, DifferencesAcrossTheWrap) {
  EXPECT_EQ(dw_diff(100, 40), 60);
  EXPECT_EQ(dw_diff(40, 100), -60);
  EXPECT_EQ(dw_diff(5, kDwMask - 4), 10);  // wrapped between the two stamps
  EXPECT_EQ(dw_diff(kDwMask - 4, 5), -10);
  EXPECT_EQ(dw_forward(5, kDwMask - 4), 10u);
  EXPECT_EQ(dw_wrap(kDwWrap + 7), 7u);
  EXPECT_EQ(dw_wrap(int64_t{-1}), kDwMask);
  EXPECT_TRUE(is_dw_timestamp(kDwMask));
  EXPECT_FALSE(is_dw_timestamp(kDwWrap));
}

TEST(Dw1000Time, SecondsToTicksRoundsToTheNearestTick) {
  EXPECT_EQ(seconds_to_ticks(1e-3), 63897600);
  EXPECT_EQ(seconds_to_ticks(0.49 * kDwTick), 0);
  EXPECT_EQ(seconds_to_ticks(0.51 * kDwTick), 1);
  EXPECT_EQ(seconds_to_ticks(-1.6 * kDwTick), -2);
}

TEST(Dw1000Time, UnwrapperFollowsSeveralWrapsAndLateValues) {
  Unwrapper u;
  const uint64_t step = kDwWrap / 5;  // 3.4 s per step: five steps per wrap
  int64_t expected = static_cast<int64_t>(kDwMask - 1000);
  EXPECT_EQ(u.unwrap(dw_wrap(expected)), expected);
  for (int i = 0; i < 12; ++i) {
    expected += static_cast<int64_t>(step);
    EXPECT_EQ(u.unwrap(dw_wrap(expected)), expected) << i;
    // A late value from 1 s earlier is placed before the current one and does not move the state.
    const int64_t late = expected - seconds_to_ticks(1.0);
    EXPECT_EQ(u.unwrap(dw_wrap(late)), late);
  }
  EXPECT_GT(expected, static_cast<int64_t>(2 * kDwWrap));
}

}  // namespace
}  // namespace rtls::ranging
