// Wireless anchor clock synchronisation (per-anchor Kalman filter on offset and drift) on simulated
// clocks with ±20 ppm drifts, arbitrary offsets and 100 ps timestamp noise.
#include "rtls/ranging/wireless_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rtls/core/constants.hpp"

namespace rtls::ranging {
namespace {

constexpr double kSigma = 100e-12;  // RX timestamp noise

struct Clocks {
  std::vector<double> offset, drift, tof;
  double local(int i, double t) const {
    return offset[static_cast<size_t>(i)] + (1 + drift[static_cast<size_t>(i)]) * t;
  }
  double reference_time(double t) const { return local(0, t); }
};

Clocks make_clocks(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> drift(-20e-6, 20e-6), offset(0, 17), dist(5, 60);
  Clocks c;
  for (int i = 0; i < n; ++i) {
    c.drift.push_back(drift(rng));
    c.offset.push_back(offset(rng));
    c.tof.push_back(i == 0 ? 0.0 : dist(rng) / kSpeedOfLightVacuum);
  }
  return c;
}

/// Sends the reference's sync packet k (at true time 0.1·k) to every anchor in `to`.
void sync_round(WirelessSync& s, const Clocks& c, int k, std::mt19937_64& rng, const std::vector<int>& to,
                double extra = 0.0) {
  std::normal_distribution<double> noise(0, kSigma);
  const double t = 0.1 * k;
  for (const int i : to)
    s.on_sync(i, c.local(i, t + c.tof[static_cast<size_t>(i)]) + noise(rng) + extra, c.reference_time(t));
}

TEST(WirelessSync, RecoversTwentyPpmClocksBelowTheTimestampNoise) {
  const int n = 6;
  const Clocks c = make_clocks(n, 20);
  WirelessSync sync(0, c.tof);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<int> all;
  for (int i = 1; i < n; ++i) all.push_back(i);
  double sq = 0;
  int count = 0;
  for (int k = 0; k < 300; ++k) {  // 30 s of 10 Hz sync
    sync_round(sync, c, k, rng, all);
    if (k < 10) continue;          // first second: convergence
    for (int j = 0; j < 5; ++j) {  // blinks anywhere between this sync and the next
      const double t = 0.1 * k + 0.1 * u(rng);
      for (int i = 1; i < n; ++i) {
        const auto tau = sync.to_reference(i, c.local(i, t));  // noise-free stamp: only the clock error
        ASSERT_TRUE(tau.has_value());
        const double err = *tau - c.reference_time(t);
        sq += err * err;
        ++count;
      }
    }
  }
  const double rms = std::sqrt(sq / count);
  RecordProperty("clock_error_rms_ps", std::to_string(rms * 1e12));
  EXPECT_LT(rms, 0.5 * kSigma) << rms;  // clock-induced arrival error well below one stamp's noise
  // The estimated drift is the relative frequency offset to the reference.
  for (int i = 1; i < n; ++i) {
    const SyncHealth h = sync.health(i, c.reference_time(29.9));
    const double true_drift = (1 + c.drift[static_cast<size_t>(i)]) / (1 + c.drift[0]) - 1;
    EXPECT_NEAR(h.drift, true_drift, 1e-9) << i;
    EXPECT_TRUE(h.usable);
    EXPECT_EQ(h.updates, 300);
    EXPECT_LT(h.residual_rms, 2 * kSigma);
    EXPECT_GT(h.residual_rms, 0.5 * kSigma);
    EXPECT_LT(h.offset_sigma, kSigma);
  }
  EXPECT_TRUE(sync.health(0, 0.0).usable);  // the reference is the timebase
}

TEST(WirelessSync, StaleAnchorsAreRejectedAndReportedWithTheirAge) {
  const Clocks c = make_clocks(4, 21);
  WirelessSync sync(0, c.tof);
  std::mt19937_64 rng(2);
  for (int k = 0; k <= 50; ++k)
    sync_round(sync, c, k, rng, k <= 20 ? std::vector<int>{1, 2, 3} : std::vector<int>{1, 2});
  // Anchor 3's last sync was at 2.0 s; max_age is 0.4 s.
  EXPECT_TRUE(sync.to_reference(3, c.local(3, 2.3)).has_value());
  EXPECT_FALSE(sync.to_reference(3, c.local(3, 2.5)).has_value());
  EXPECT_TRUE(sync.to_reference(2, c.local(2, 5.05)).has_value());
  const SyncHealth h = sync.health(3, c.reference_time(5.0));
  EXPECT_FALSE(h.usable);
  EXPECT_NEAR(h.age, 3.0, 0.01);
  EXPECT_EQ(sync.stats().arrivals_stale, 1u);
  // Never synchronised, or only once: not usable.
  WirelessSync fresh(0, c.tof);
  EXPECT_FALSE(fresh.to_reference(1, 1.0).has_value());
  fresh.on_sync(1, c.local(1, c.tof[1]), c.reference_time(0));
  EXPECT_FALSE(fresh.to_reference(1, c.local(1, 0.05)).has_value());
  EXPECT_EQ(fresh.stats().arrivals_stale, 2u);
}

TEST(WirelessSync, OutlierSyncIsRejectedAndAClockJumpRestartsTheFilter) {
  const Clocks c = make_clocks(3, 22);
  WirelessSync sync(0, c.tof);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 50; ++k) sync_round(sync, c, k, rng, {1, 2}, k == 30 ? 50e-9 : 0.0);
  EXPECT_EQ(sync.health(1, 0).rejected, 1);
  EXPECT_EQ(sync.stats().syncs_rejected, 2u);  // anchors 1 and 2
  const auto tau = sync.to_reference(1, c.local(1, 4.95));
  ASSERT_TRUE(tau.has_value());
  EXPECT_NEAR(*tau, c.reference_time(4.95), 0.2e-9);

  // Anchor 2's counter jumps by 1 µs at 5 s and stays there.
  Clocks jumped = c;
  jumped.offset[2] += 1e-6;
  for (int k = 50; k < 80; ++k) sync_round(sync, jumped, k, rng, {1, 2});
  const SyncHealth h = sync.health(2, jumped.reference_time(7.9));
  EXPECT_EQ(h.restarts, 1);
  EXPECT_EQ(h.updates, 80 - 52);  // restarted by the third rejected packet (k = 52)
  const auto after = sync.to_reference(2, jumped.local(2, 7.95));
  ASSERT_TRUE(after.has_value());
  EXPECT_NEAR(*after, jumped.reference_time(7.95), 0.3e-9);
}

TEST(WirelessSync, InvalidInputIsIgnored) {
  const Clocks c = make_clocks(3, 23);
  WirelessSync sync(0, c.tof);
  EXPECT_FALSE(sync.on_sync(0, 1.0, 1.0));  // the reference does not sync to itself
  EXPECT_FALSE(sync.on_sync(5, 1.0, 1.0));
  EXPECT_FALSE(sync.on_sync(1, std::nan(""), 1.0));
  EXPECT_EQ(sync.stats().syncs, 0u);
  EXPECT_FALSE(sync.to_reference(-1, 1.0).has_value());
}

}  // namespace
}  // namespace rtls::ranging
