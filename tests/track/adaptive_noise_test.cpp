// The learned measurement noise (adaptive_noise.hpp): it finds the true σ from either side of the
// configured one, NLOS rows move it little, its bounds hold, and on clean Gaussian data the filter
// stays as good as the one told the true σ (the posterior CRLB of a linear-Gaussian track).
#include "rtls/track/adaptive_noise.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rtls/track/tracker.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

Vec3 loop(double t) { return {5 + 2 * std::cos(0.4 * t), 4 + 2 * std::sin(0.4 * t), 1.4}; }

// Ranges of every anchor with σ_true; records say nothing of their σ (the default applies).
// nlos_share of them are 1 m long.
Epoch ranges_at(const AnchorSet& a, double t, double sigma_true, double nlos_share, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma_true);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Epoch e;
  e.t = t;
  e.tag = "T";
  const Vec3 p = loop(t);
  for (int i = 0; i < a.size(); ++i) {
    const double blocked = u(rng) < nlos_share ? 1.0 : 0.0;
    e.ranges.push_back({i, (p - a.position(i)).norm() + n(rng) + blocked, 0.0, 1.0, kNaN});
  }
  return e;
}

struct RunResult {
  double scale = 0.0;  ///< learned σ factor of ranges
  double rmse = 0.0;   ///< after the first 10 s
  double nees = 0.0;   ///< mean position NEES / 3 after the first 10 s
};

RunResult run(double sigma_true, double nlos_share, bool adaptive, double configured, uint64_t seed) {
  const AnchorSet a = test::room();
  TrackerOptions o;
  o.accel_density = 0.1;
  o.solve.noise.range_sigma = configured;
  o.adaptive.enabled = adaptive;
  o.honest.enabled = false;  // the filter's own P (honest_covariance_test.cpp tests the reported one)
  Tracker tr(o, a);
  std::mt19937_64 rng(seed);
  double sum = 0.0, nees = 0.0;
  int n = 0;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k;
    const auto out = tr.process(ranges_at(a, t, sigma_true, nlos_share, rng));
    if (out.event != TrackEvent::kFix || t < 10.0) continue;
    const Vec3 e = out.fix.p - loop(t);
    sum += e.squaredNorm();
    nees += e.dot(out.fix.cov.ldlt().solve(e)) / 3.0;
    ++n;
  }
  return {tr.noise().scale(0), std::sqrt(sum / n), nees / n};
}

TEST(AdaptiveNoise, LearnsTheTrueSigmaFromBelowAndAbove) {
  for (double truth : {0.06, 0.10, 0.25}) {
    const RunResult r = run(truth, 0.0, true, 0.10, 11);
    EXPECT_NEAR(r.scale, truth / 0.10, 0.1 * truth / 0.10) << "true sigma " << truth;
    // The filter then states its uncertainty honestly: mean NEES per dimension near 1.
    EXPECT_GT(r.nees, 0.6) << truth;
    EXPECT_LT(r.nees, 1.5) << truth;
  }
}

TEST(AdaptiveNoise, AFilterToldTheWrongSigmaIsOverconfidentWithoutIt) {
  // σ_true = 0.3 m, configured 0.1 m: without learning the NEES is several times too large.
  const RunResult fixed = run(0.30, 0.0, false, 0.10, 12);
  const RunResult learned = run(0.30, 0.0, true, 0.10, 12);
  EXPECT_GT(fixed.nees, 3.0);
  EXPECT_LT(learned.nees, 1.5);
  EXPECT_LE(learned.rmse, 1.05 * fixed.rmse);
}

TEST(AdaptiveNoise, OneInTenRangesOneMetreLongMovesItLittle) {
  const RunResult r = run(0.10, 0.10, true, 0.10, 13);
  EXPECT_GT(r.scale, 0.9);
  EXPECT_LT(r.scale, 1.35);  // winsorised at 3 σ: the blocked rows count, but bounded
  EXPECT_LT(r.rmse, 0.15);
}

TEST(AdaptiveNoise, CleanGaussianDataIsTrackedAsWellAsWithTheTrueSigma) {
  // Monte Carlo over seeds: the learning filter against the one configured with the true σ (whose
  // covariance is the posterior CRLB of this linear-Gaussian track up to linearisation).
  double learned = 0.0, oracle = 0.0;
  for (uint64_t seed = 100; seed < 112; ++seed) {
    learned += run(0.10, 0.0, true, 0.10, seed).rmse;
    oracle += run(0.10, 0.0, false, 0.10, seed).rmse;
  }
  EXPECT_LT(learned / oracle, 1.03);
  EXPECT_GT(learned / oracle, 0.90);
}

void learn_at_posterior(AdaptiveNoise& noise, const AdaptiveNoiseOptions& o, const ObsList& rows,
                        const AnchorSet& a, const TrackState& s) {
  std::vector<RowLinearisation> at;
  for (int i = 0; i < rows.n; ++i) at.push_back(linearise_row(rows.rows[static_cast<size_t>(i)], a, s, s.x));
  noise.learn(o, rows, at, s);
}

TEST(AdaptiveNoise, StaysWithinItsBoundsAndStartsFromThePrior) {
  AdaptiveNoise noise;
  for (int k = 0; k < kKinds; ++k) EXPECT_EQ(noise.scale(k), 1.0);
  // Residuals of 100 σ at a certain state: the scale climbs to max_scale and no further.
  const AnchorSet a = test::room();
  TrackState s = initial_state(MotionModel{}, 0.0, loop(0.0), Mat3::Identity() * 1e-12, 1e-6, 1e-6);
  AdaptiveNoiseOptions o;
  ObsList rows;
  std::mt19937_64 rng(1);
  collect_observations(ranges_at(a, 0.0, 1e-12, 0.0, rng), a, NoiseModel{}, rows);
  for (int i = 0; i < rows.n; ++i) rows.rows[static_cast<size_t>(i)].z += 10.0;
  for (int k = 0; k < 2000; ++k) {
    ObsList scaled = rows;
    noise.apply(scaled);
    learn_at_posterior(noise, o, scaled, a, s);
  }
  EXPECT_DOUBLE_EQ(noise.scale(0), o.max_scale);
  EXPECT_EQ(noise.scale(1), 1.0);  // no TDOA seen
  // Exact residuals of zero at a certain state: down to min_scale.
  for (int i = 0; i < rows.n; ++i) rows.rows[static_cast<size_t>(i)].z -= 10.0;
  for (int k = 0; k < 2000; ++k) {
    ObsList scaled = rows;
    noise.apply(scaled);
    learn_at_posterior(noise, o, scaled, a, s);
  }
  EXPECT_NEAR(noise.scale(0), o.min_scale, 1e-6);
  noise.reset();
  EXPECT_EQ(noise.scale(0), 1.0);
}

}  // namespace
}  // namespace rtls::track
