// Antenna-delay calibration from simulated AltDS exchanges between devices at known distances.
#include "rtls/ranging/antenna_delay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/twr_exchange.hpp"

namespace rtls::ranging {
namespace {

constexpr double kC = kSpeedOfLightVacuum;
const std::vector<double> kTrueDelay = {257.1e-9, 255.3e-9, 258.8e-9, 256.0e-9};
const double kDistance[4][4] = {
    {0, 4.0, 6.5, 9.1}, {4.0, 0, 5.2, 7.7}, {6.5, 5.2, 0, 3.3}, {9.1, 7.7, 3.3, 0}};

/// `per_pair` AltDS ranges between every pair, processed with zero delays (what an uncalibrated
/// system measures).
std::vector<DelayObservation> observe(int per_pair, uint64_t seed, double noise) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<uint64_t> offset(0, uint64_t{1} << 40);
  std::uniform_real_distribution<double> drift(-10e-6, 10e-6);
  std::vector<DelayObservation> obs;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      for (int k = 0; k < per_pair; ++k) {
        ExchangeConfig c;
        c.method = TwrMethod::kAltDs;
        c.distance = kDistance[i][j];
        c.reply_a = 800e-6;
        c.reply_b = 400e-6;
        c.timestamp_noise = noise;
        const TwrDevice a{{offset(rng), drift(rng)},
                          AntennaDelays::symmetric(kTrueDelay[static_cast<size_t>(i)])};
        const TwrDevice b{{offset(rng), drift(rng)},
                          AntennaDelays::symmetric(kTrueDelay[static_cast<size_t>(j)])};
        const TwrTimestamps ts = simulate_exchange(c, a, b, 0.01 * k, rng);
        obs.push_back({i, j, estimate_tof(TwrMethod::kAltDs, ts, {}, {}) * kC, kDistance[i][j]});
      }
  return obs;
}

TEST(AntennaDelay, AllPairsRecoverEveryDeviceDelayWithinItsUncertainty) {
  const auto obs = observe(30, 1, 100e-12);
  const AntennaDelayFit fit = calibrate_antenna_delays(obs, 4);
  ASSERT_EQ(fit.status, DelayFitStatus::kOk);
  EXPECT_EQ(fit.dof, 6 * 30 - 4);
  // Range SD of AltDS with 100 ps stamps ≈ 2.6 cm; the fit's estimate of it must agree.
  EXPECT_NEAR(fit.range_sigma, 0.026, 0.005);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(fit.delay[static_cast<size_t>(i)], kTrueDelay[static_cast<size_t>(i)],
                4 * fit.sigma[static_cast<size_t>(i)])
        << i;
    EXPECT_GT(fit.sigma[static_cast<size_t>(i)], 0.0);
    EXPECT_LT(fit.sigma[static_cast<size_t>(i)], 0.05e-9);  // < 1.5 cm of range per device
  }
}

TEST(AntennaDelay, ReportedSigmaMatchesTheMonteCarloSpread) {
  std::vector<double> est;
  double reported = 0;
  for (uint64_t seed = 10; seed < 50; ++seed) {
    const AntennaDelayFit fit = calibrate_antenna_delays(observe(5, seed, 150e-12), 4);
    ASSERT_EQ(fit.status, DelayFitStatus::kOk);
    est.push_back(fit.delay[2]);
    reported += fit.sigma[2] / 40;
  }
  double mean = 0, sq = 0;
  for (const double e : est) mean += e / static_cast<double>(est.size());
  for (const double e : est) sq += (e - mean) * (e - mean);
  const double spread = std::sqrt(sq / static_cast<double>(est.size() - 1));
  EXPECT_NEAR(spread / reported, 1.0, 0.35);  // 40 fits: the SD of an SD estimate is ≈ 11 %
  EXPECT_NEAR(mean, kTrueDelay[2], 3 * spread / std::sqrt(40.0));
}

TEST(AntennaDelay, OnePairIsUnobservableUnlessOneDelayIsKnown) {
  std::vector<DelayObservation> obs;
  for (const auto& o : observe(10, 3, 50e-12))
    if (o.device_i == 0 && o.device_j == 1) obs.push_back(o);
  EXPECT_EQ(calibrate_antenna_delays(obs, 2).status, DelayFitStatus::kUnobservable);
  const std::pair<int, double> known[] = {{0, kTrueDelay[0]}};
  DelayFitOptions o;
  o.fixed = known;
  const AntennaDelayFit fit = calibrate_antenna_delays(obs, 2, o);
  ASSERT_EQ(fit.status, DelayFitStatus::kOk);
  EXPECT_EQ(fit.delay[0], kTrueDelay[0]);
  EXPECT_EQ(fit.sigma[0], 0.0);
  EXPECT_NEAR(fit.delay[1], kTrueDelay[1], 4 * fit.sigma[1]);
  // The pair's combined bias is the mean excess range.
  std::vector<double> ranges;
  for (const auto& ob : obs) ranges.push_back(ob.measured_range);
  const PairBias b = pair_bias(ranges, 4.0);
  EXPECT_NEAR(b.bias, kC * (kTrueDelay[0] + kTrueDelay[1]), 4 * b.standard_error);
  EXPECT_EQ(b.n, 10);
}

TEST(AntennaDelay, BadInputIsReported) {
  EXPECT_EQ(calibrate_antenna_delays(std::vector<DelayObservation>{{0, 0, 1.0, 1.0}}, 2).status,
            DelayFitStatus::kInvalidInput);
  EXPECT_EQ(calibrate_antenna_delays(std::vector<DelayObservation>{{0, 5, 1.0, 1.0}}, 2).status,
            DelayFitStatus::kInvalidInput);
  EXPECT_EQ(calibrate_antenna_delays(std::vector<DelayObservation>{{0, 1, std::nan(""), 1.0}}, 2).status,
            DelayFitStatus::kInvalidInput);
  EXPECT_EQ(calibrate_antenna_delays(std::vector<DelayObservation>{{0, 1, 1.0, 1.0}}, 3).status,
            DelayFitStatus::kTooFewObservations);
  EXPECT_EQ(delay_fit_status_name(DelayFitStatus::kUnobservable), "unobservable");
}

}  // namespace
}  // namespace rtls::ranging
