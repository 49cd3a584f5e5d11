// The covariance a fix reports (honest_covariance.hpp): on white Gaussian noise it is the filter's
// P; with errors that persist from epoch to epoch (per-anchor offsets) it covers them where P does
// not; a filter that no longer explains its measurements says so.
#include "rtls/track/honest_covariance.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "rtls/track/tracker.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

Vec3 figure(double t) { return {5 + 2.5 * std::sin(0.3 * t), 4 + 2 * std::sin(0.6 * t), 1.3}; }

struct Outcome {
  double rho = 0.0;        ///< learned persistent share of ranges
  double inside99 = 0.0;   ///< share of fixes inside their own 99 % ellipsoid
  double trace_ratio = 0;  ///< mean trace(reported) / trace(P)
  int high_residual = 0;   ///< fixes flagged
};

struct Stream {
  bool tdoa = false;        ///< TDOAs of a ring of pairs (0,1), (1,2) … and (0,4) … each twice an epoch
  bool per_anchor = true;   ///< HonestCovarianceOptions::per_anchor
  double anchor_error = 0;  ///< m: three anchors surveyed this far off in x
};

// Ranges (or TDOAs) of a tag on a figure-eight at 10 Hz for 80 s: white noise σ_w plus, per anchor, a
// constant offset drawn with σ_b (the per-anchor biases of real logs).
Outcome run(double sigma_w, double sigma_b, bool honest, uint64_t seed, Stream stream = {}) {
  const AnchorSet a = test::room();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> white(0.0, sigma_w), offset(0.0, std::max(sigma_b, 1e-12));
  std::vector<double> bias(static_cast<size_t>(a.size()));
  for (double& b : bias) b = sigma_b > 0 ? offset(rng) : 0.0;
  TrackerOptions o;
  o.accel_density = 0.1;
  o.solve.noise.range_sigma = std::sqrt(sigma_w * sigma_w + sigma_b * sigma_b);
  o.solve.noise.tdoa_sigma = std::sqrt(sigma_w * sigma_w + 2 * sigma_b * sigma_b);
  o.honest.enabled = honest;
  o.honest.per_anchor = stream.per_anchor;
  if (stream.tdoa) o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;  // pairs without one reference
  Tracker tr(o, a);
  Outcome out;
  int n = 0, inside = 0;
  for (int k = 0; k < 800; ++k) {
    Epoch e;
    e.t = 0.1 * k;
    e.tag = "T";
    const Vec3 p = figure(e.t);
    auto range = [&](int i) {
      Vec3 anchor = a.position(i);
      if (i < 3) anchor.x() += stream.anchor_error;  // surveyed positions that are wrong
      return (p - anchor).norm() + bias[static_cast<size_t>(i)];
    };
    for (int i = 0; i < a.size(); ++i) {
      if (!stream.tdoa) {
        e.ranges.push_back({i, range(i) + white(rng), 0.0, 1.0, kNaN});
        continue;
      }
      for (int j : {(i + 1) % 8, (i + 4) % 8}) {
        if (j < i && j == (i + 4) % 8) continue;  // each cross pair once
        for (int twice = 0; twice < 2; ++twice)
          e.tdoas.push_back({i, j, range(j) - range(i) + white(rng), 0.0, 1.0, kNaN});
      }
    }
    const auto r = tr.process(e);
    if (r.event != TrackEvent::kFix || e.t < 20.0) continue;
    const Vec3 err = r.fix.p - p;
    inside += err.dot(r.fix.cov.ldlt().solve(err)) <= 11.344866730144373;
    out.trace_ratio += r.fix.cov.trace() / tr.state().position_cov().trace();
    out.high_residual += (r.fix.flags & fix_flag::kHighResidual) != 0;
    ++n;
  }
  out.rho = tr.honesty().rho(stream.tdoa ? 1 : 0);
  out.inside99 = static_cast<double>(inside) / n;
  out.trace_ratio /= n;
  return out;
}

TEST(HonestCovariance, WhiteGaussianNoiseReportsTheFiltersOwnCovariance) {
  double rho = 0.0, ratio = 0.0, inside = 0.0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const Outcome r = run(0.10, 0.0, true, seed);
    rho += r.rho / 6;
    ratio += r.trace_ratio / 6;
    inside += r.inside99 / 6;
    EXPECT_EQ(r.high_residual, 0) << seed;
  }
  EXPECT_LT(rho, 0.1);
  EXPECT_LT(ratio, 1.25);  // at most a little above P: no lost efficiency to speak of
  EXPECT_GT(inside, 0.97);
}

TEST(HonestCovariance, PersistentPerAnchorOffsetsAreCoveredWherePIsNot) {
  // White 3 cm plus per-anchor offsets of 10 cm: P averages the offsets away, the errors keep them.
  double with = 0.0, without = 0.0, rho = 0.0;
  for (uint64_t seed = 10; seed < 16; ++seed) {
    const Outcome h = run(0.03, 0.10, true, seed);
    with += h.inside99 / 6;
    rho += h.rho / 6;
    without += run(0.03, 0.10, false, seed).inside99 / 6;
  }
  EXPECT_GT(rho, 0.5);  // most of the row variance persists, and the filter learns that
  EXPECT_LT(without, 0.8);
  EXPECT_GT(with, 0.95);
}

TEST(HonestCovariance, TdoaRowsSharingABiasedAnchorShareItsError) {
  // Each anchor's offset enters two ring pairs with opposite signs, and each pair comes twice an epoch:
  // rows taken as independent count the same error four times over (UTIL's flights were at 80 %
  // coverage that way); as errors of anchors they are covered.
  double per_anchor = 0.0, per_row = 0.0, rho = 0.0;
  for (uint64_t seed = 30; seed < 36; ++seed) {
    const Outcome h = run(0.03, 0.10, true, seed, {.tdoa = true});
    per_anchor += h.inside99 / 6;
    rho += h.rho / 6;
    per_row += run(0.03, 0.10, true, seed, {.tdoa = true, .per_anchor = false}).inside99 / 6;
  }
  EXPECT_GT(rho, 0.5);
  EXPECT_GT(per_anchor, 0.95);
  EXPECT_LT(per_row, per_anchor - 0.1);
}

TEST(HonestCovariance, AFilterThatNoLongerExplainsItsRangesSaysSo) {
  // Three of eight anchors surveyed 1.5 m off: no position explains the ranges of an epoch. The
  // learned noise climbs to its bound and the persistent share to its own: the fixes are flagged
  // high_residual and their covariance is many times the filter's.
  const Outcome r = run(0.05, 0.0, true, 21, {.anchor_error = 1.5});
  EXPECT_GT(r.trace_ratio, 2.0);
  EXPECT_GT(r.high_residual, 300);  // of 600 fixes after the first 20 s (the bound takes a while)
}

TEST(HonestCovariance, StartsAtThePriorAndResets) {
  HonestCovariance h;
  for (int k = 0; k < kKinds; ++k) EXPECT_EQ(h.rho(k), 0.0);
  EXPECT_EQ(h.mean_nis(), 1.0);
  TrackState s;
  s.dims = 3;
  s.x = StateVec::Zero(6);
  s.P = StateMat::Identity(6, 6) * 0.01;
  bool high = true;
  const Mat3 c = h.report(HonestCovarianceOptions{}, s, high);
  EXPECT_FALSE(high);
  EXPECT_TRUE(c.isApprox(Mat3::Identity() * 0.01));
}

}  // namespace
}  // namespace rtls::track
