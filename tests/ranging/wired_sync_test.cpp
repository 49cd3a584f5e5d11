// Fibre / wired synchronisation with TDC time differencing: cable delays removed exactly, 25 ps
// quantisation error uniform with σ = q/√12 (the fire-rescue system).
#include "rtls/ranging/wired_sync.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

#include "rtls/core/constants.hpp"
#include "rtls/core/types.hpp"

namespace rtls::ranging {
namespace {

constexpr double kQ = 25e-12;

TEST(WiredSync, TdcQuantisationErrorIsUniformWithSigmaQOverRoot12) {
  std::mt19937_64 rng(25);
  std::uniform_real_distribution<double> interval(-30e-9, 30e-9);
  const int n = 20000;
  std::array<int, 10> bins{};
  double sum = 0, sq = 0, lo = 1, hi = -1;
  for (int i = 0; i < n; ++i) {
    const double dt = interval(rng);
    const double err = tdc_quantise(dt, kQ) - dt;
    sum += err;
    sq += err * err;
    lo = std::min(lo, err);
    hi = std::max(hi, err);
    ++bins[static_cast<size_t>(std::clamp(static_cast<int>((err / kQ + 0.5) * 10), 0, 9))];
  }
  const double sigma = tdc_sigma(kQ);
  RecordProperty("error_rms_ps", std::to_string(std::sqrt(sq / n) * 1e12));
  RecordProperty("error_mean_ps", std::to_string(sum / n * 1e12));
  EXPECT_NEAR(sigma, 7.217e-12, 0.001e-12);
  EXPECT_NEAR(sum / n, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq / n), sigma, 0.02 * sigma);
  EXPECT_GE(lo, -kQ / 2);
  EXPECT_LT(hi, kQ / 2);
  // Uniform: each tenth of the step holds 10 % of the errors (binomial SD ≈ 0.2 %).
  for (const int b : bins) EXPECT_NEAR(b / static_cast<double>(n), 0.1, 0.01);
  // In range difference: 7.49 mm per step, 2.16 mm 1σ.
  EXPECT_NEAR(kQ * kSpeedOfLightVacuum, 7.4948e-3, 1e-6);
  EXPECT_NEAR(sigma * kSpeedOfLightVacuum, 2.16e-3, 0.01e-3);
}

TEST(WiredSync, CableDelaysAreRemovedAndOnlyQuantisationRemains) {
  // Fire-rescue anchors: the air anchor on a long fibre up the ladder.
  const std::array<Vec3, 4> anchors{Vec3(0, 0, 2.85), Vec3(0, 4, 0.5), Vec3(4, 4, 0.5), Vec3(4, 0, 0.5)};
  const WiredSync sync({412.7e-9, 101.3e-9, 98.9e-9, 150.2e-9}, kQ);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  double sq = 0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p(4 * u(rng), 4 * u(rng), 2 * u(rng));
    const double t_emit = 10 * u(rng);
    const double t0 = t_emit + (p - anchors[0]).norm() / kSpeedOfLightVacuum;
    for (int i = 1; i < 4; ++i) {
      const double ti = t_emit + (p - anchors[static_cast<size_t>(i)]).norm() / kSpeedOfLightVacuum;
      const double measured = sync.difference(i, 0, sync.measure(i, ti, 0, t0));
      const double err = measured - (ti - t0);
      EXPECT_LE(std::abs(err), kQ / 2 + 1e-15);
      sq += err * err;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(sq / n), tdc_sigma(kQ), 0.05 * tdc_sigma(kQ));
  EXPECT_DOUBLE_EQ(sync.arrival(0, 1.0 + 412.7e-9), 1.0);
  EXPECT_THROW(WiredSync({0.0}, 0.0), std::invalid_argument);
  EXPECT_THROW(WiredSync({std::nan("")}, kQ), std::invalid_argument);
}

}  // namespace
}  // namespace rtls::ranging
