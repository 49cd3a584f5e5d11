// Simulated message exchanges (drifting, offset, wrapping 40-bit clocks; antenna delays; timestamp
// noise) against the closed-form error model, and the Table 3.5 trend of the dissertation.
#include "rtls/ranging/twr_exchange.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/dw1000_time.hpp"
#include "rtls/ranging/twr_error.hpp"
#include "twr_test_units.hpp"

namespace rtls::ranging {
namespace {

using namespace twr_test;  // NOLINT(google-build-using-namespace): kPpm, kUs, ..., kAll

ExchangeConfig config(TwrMethod m, double distance, double ra, double rb) {
  ExchangeConfig c;
  c.method = m;
  c.distance = distance;
  c.reply_a = ra;
  c.reply_b = rb;
  return c;
}

TEST(TwrExchange, AltDsIsExactWithoutDriftForAnyRepliesAcrossTheWrap) {
  std::mt19937_64 rng(1);
  const AntennaDelays delay{257e-9, 257e-9};
  for (const auto& [ra, rb] :
       {std::pair{490 * kUs, 490 * kUs}, {4640 * kUs, 400 * kUs}, {100 * kUs, 3000 * kUs}}) {
    // Clocks started so that the counters wrap in the middle of the exchange.
    const TwrDevice a{{kDwMask - seconds_to_ticks(200 * kUs), 0.0}, delay};
    const TwrDevice b{{kDwMask - seconds_to_ticks(50 * kUs), 0.0}, delay};
    const ExchangeConfig c = config(TwrMethod::kAltDs, 12.0, ra, rb);
    const TwrTimestamps ts = simulate_exchange(c, a, b, 0.0, rng);
    EXPECT_LT(ts.resp_rx, ts.poll_tx);  // the wrap happened
    const double tof = estimate_tof(TwrMethod::kAltDs, ts, delay, delay);
    // Only tick rounding is left (each stamp ±½ tick ≈ 7.8 ps).
    EXPECT_NEAR(tof * kSpeedOfLightVacuum, 12.0, 0.006) << ra << " " << rb;
  }
}

TEST(TwrExchange, SimulatedMeanMatchesTheClosedFormForEveryMethod) {
  struct Case {
    double ra, rb, ea, eb, xi;
  };
  const Case cases[] = {{490 * kUs, 490 * kUs, 0, 0, 1 * kPpm},
                        {490 * kUs, 490 * kUs, 10 * kPpm, -10 * kPpm, 1 * kPpm},
                        {840 * kUs, 400 * kUs, 10 * kPpm, -10 * kPpm, 1 * kPpm},
                        {1640 * kUs, 400 * kUs, 20 * kPpm, -5 * kPpm, 0},
                        {400 * kUs, 840 * kUs, -15 * kPpm, 15 * kPpm, 2 * kPpm}};
  for (const Case& k : cases)
    for (const TwrMethod m : kAll) {
      ExchangeConfig c = config(m, 5.0, k.ra, k.rb);
      c.xi_aba = c.xi_bab = k.xi;
      c.t_ack = k.rb;
      c.timestamp_noise = 50e-12;
      const TwrMonteCarlo mc = run_twr_monte_carlo(c, k.ea, k.eb, 400, 7);
      const double analytic =
          tof_error_closed_form(m, 5.0 / kSpeedOfLightVacuum, k.ra, k.rb, {k.ea, k.eb, k.xi, k.xi, k.rb});
      // Standard error of the mean ≈ 50 ps / √400 = 2.5 ps; allow 5 of them plus rounding.
      EXPECT_NEAR(mc.mean_tof_error, analytic, 0.015 * kNs)
          << twr_method_name(m) << " " << k.ra << " " << k.ea;
      EXPECT_LT(mc.std_tof_error, 0.08 * kNs);
      EXPECT_GT(mc.std_tof_error, 0.02 * kNs);  // the noise is really there
    }
}

TEST(TwrExchange, SsErrorIsHalfTheRelativeDriftTimesTheReply) {
  for (const double rb : {200 * kUs, 1 * kMs, 4 * kMs}) {
    const TwrMonteCarlo mc = run_twr_monte_carlo(config(TwrMethod::kSs, 3.0, 0, rb), 8 * kPpm, 0, 50, 3);
    EXPECT_NEAR(mc.mean_tof_error, 0.5 * 8 * kPpm * rb + 8 * kPpm * 3.0 / kSpeedOfLightVacuum, 0.005 * kNs);
  }
}

TEST(TwrExchange, SdsPicksUpReplyAsymmetryAltDsDoesNot) {
  const double ea = 12 * kPpm, eb = -8 * kPpm;
  const ExchangeConfig sds = config(TwrMethod::kSds, 8.0, 2400 * kUs, 400 * kUs);
  const ExchangeConfig alt = config(TwrMethod::kAltDs, 8.0, 2400 * kUs, 400 * kUs);
  const TwrMonteCarlo s = run_twr_monte_carlo(sds, ea, eb, 100, 11);
  const TwrMonteCarlo a = run_twr_monte_carlo(alt, ea, eb, 100, 11);
  EXPECT_NEAR(s.mean_tof_error, 0.25 * (ea - eb) * (400 - 2400) * kUs, 0.005 * kNs);  // −10 ns
  EXPECT_NEAR(a.mean_tof_error, 0.0, 0.005 * kNs);
}

TEST(TwrExchange, UncorrectedAntennaDelaysBiasTheRangeByTheirSum) {
  const AntennaDelays da = AntennaDelays::symmetric(250e-9), db = AntennaDelays::symmetric(260e-9);
  const ExchangeConfig c = config(TwrMethod::kAltDs, 6.0, 500 * kUs, 500 * kUs);
  const TwrMonteCarlo known = run_twr_monte_carlo(c, 5 * kPpm, -5 * kPpm, 50, 5, da, db);
  EXPECT_NEAR(known.mean_range_error, 0.0, 0.003);
  // Processing that ignores the delays: the range is long by c·(δ_A + δ_B).
  std::mt19937_64 rng(9);
  const TwrTimestamps ts = simulate_exchange(c, {{123, 5 * kPpm}, da}, {{456789, -5 * kPpm}, db}, 0.2, rng);
  const double r = estimate_tof(TwrMethod::kAltDs, ts, {}, {}) * kSpeedOfLightVacuum;
  EXPECT_NEAR(r - 6.0, kSpeedOfLightVacuum * (250e-9 + 260e-9), 0.01);
}

TEST(TwrExchange, SameSeedSameResultOtherSeedOtherResult) {
  ExchangeConfig c = config(TwrMethod::kSds, 4.0, 700 * kUs, 300 * kUs);
  c.timestamp_noise = 100e-12;
  const TwrMonteCarlo a = run_twr_monte_carlo(c, 3 * kPpm, 1 * kPpm, 100, 42);
  const TwrMonteCarlo b = run_twr_monte_carlo(c, 3 * kPpm, 1 * kPpm, 100, 42);
  const TwrMonteCarlo d = run_twr_monte_carlo(c, 3 * kPpm, 1 * kPpm, 100, 43);
  EXPECT_EQ(a.mean_tof_error, b.mean_tof_error);
  EXPECT_EQ(a.std_tof_error, b.std_tof_error);
  EXPECT_NE(a.mean_tof_error, d.mean_tof_error);
}

// Table 3.5 (5.494 m, lab): t_replyB fixed at 0.40 ms, t_replyA stepped so that the reply gap grows to
// 4.24 ms. A relative clock offset of 1.57 ppm (the slope the dissertation's SDS column implies), a
// timestamp noise of 123 ps (≈ 3.2 cm of SDS/AltDS range SD) and a −1.2 cm residual bias (the
// intercept of the SDS column) reproduce both columns. As in the experiment, every formula is applied
// to the same raw exchanges.
TEST(TwrExchange, ReproducesTheTable35Trend) {
  struct Trial {
    double ta_ms, tb_ms, altds_cm, sds_cm;
  };
  const Trial table[] = {{0.4909, 0.4913, 3.44, 3.44}, {0.64, 0.40, 2.74, 2.27},  {1.14, 0.40, 3.51, 8.87},
                         {1.64, 0.40, 3.63, 15.58},    {2.14, 0.40, 3.50, 22.27}, {2.64, 0.40, 3.72, 28.60},
                         {3.14, 0.40, 3.50, 34.33},    {3.64, 0.40, 3.51, 39.17}, {4.14, 0.40, 3.59, 44.40},
                         {4.64, 0.40, 3.51, 50.75}};
  const double c = kSpeedOfLightAir;
  // Processing assumes 40 ps more delay on A than it has: ranges read short by c·40 ps ≈ 1.2 cm.
  const AntennaDelays assumed_a = AntennaDelays::symmetric(40e-12);
  std::mt19937_64 rng(35);
  std::uniform_int_distribution<uint64_t> offset(0, kDwMask);
  std::vector<double> ss_rmse;
  for (const Trial& t : table) {
    ExchangeConfig cfg = config(TwrMethod::kAltDs, 5.494, t.ta_ms * kMs, t.tb_ms * kMs);
    cfg.speed_of_light = c;
    cfg.timestamp_noise = 123e-12;
    cfg.reply_jitter = 2.3e-9;
    double sq[3] = {0, 0, 0};
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const TwrDevice a{{offset(rng), 0.785 * kPpm}, {}};
      const TwrDevice b{{offset(rng), -0.785 * kPpm}, {}};
      const TwrTimestamps ts = simulate_exchange(cfg, a, b, 0.1 * i, rng);
      int k = 0;
      for (const TwrMethod m : {TwrMethod::kAltDs, TwrMethod::kSds, TwrMethod::kSs}) {
        const double err = estimate_tof(m, ts, assumed_a, {}) * c - 5.494;
        sq[k++] += err * err;
      }
    }
    const double alt = 100 * std::sqrt(sq[0] / n), sds = 100 * std::sqrt(sq[1] / n);
    ss_rmse.push_back(100 * std::sqrt(sq[2] / n));
    RecordProperty("trial_" + std::to_string(&t - table + 1) + "_altds_sds_ss_cm",
                   std::to_string(alt) + " " + std::to_string(sds) + " " + std::to_string(ss_rmse.back()));
    EXPECT_GT(alt, 2.7 - 0.6) << t.ta_ms;  // the table's AltDS band 2.74–3.72 cm, ± the row noise
    EXPECT_LT(alt, 3.72 + 0.6) << t.ta_ms;
    if (t.ta_ms - t.tb_ms > 0.7) {  // the linear part (trials 3–10, where the drift term dominates)
      EXPECT_NEAR(sds, t.sds_cm, std::max(2.0, 0.06 * t.sds_cm)) << t.ta_ms;
    } else {  // trials 1–2: SDS at the AltDS level (trial 1: same raw data, near-symmetric replies)
      EXPECT_LT(sds, 6.0) << t.ta_ms;
      if (t.ta_ms < 0.5) {
        EXPECT_NEAR(sds, alt, 0.05);
      }
    }
  }
  // SS depends on t_replyB only, which is fixed after trial 1: roughly constant.
  for (size_t i = 2; i < ss_rmse.size(); ++i) EXPECT_NEAR(ss_rmse[i], ss_rmse[1], 0.1 * ss_rmse[1]);
}

}  // namespace
}  // namespace rtls::ranging
