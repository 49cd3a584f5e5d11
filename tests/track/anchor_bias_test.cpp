// Per-anchor bias states: exact Jacobian entries, carrying biases over a re-initialisation, and a
// simulated TDOA flight with two biased anchors where the augmented filter learns the biases and
// tracks better than the plain one.
#include "rtls/track/anchor_bias.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "rtls/track/motion_model.hpp"
#include "rtls/track/tracker.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

using test::room;

TrackState kinematic_state() {
  MotionModel m;
  return initial_state(m, 0.0, Vec3(1, 2, 3), Mat3::Identity() * 0.01, 1.0, 2.0);
}

TEST(AnchorBias, AugmentsTheStateAndPredictsTheBiasTerms) {
  TrackState s = kinematic_state();
  AnchorBiasOptions o{0.2, 1e-4};
  ASSERT_TRUE(add_bias_states(s, 8, o, nullptr));
  EXPECT_EQ(s.size(), 14);
  EXPECT_EQ(s.kinematic_size(), 6);
  EXPECT_DOUBLE_EQ(s.P(6 + 3, 6 + 3), 0.04);
  EXPECT_DOUBLE_EQ(s.P(0, 6), 0.0);
  s.x(6 + 2) = 0.1;  // b_2
  s.x(6 + 5) = 0.3;  // b_5
  // The rows as the tracker builds them (the bias coefficients come from each kind's model).
  std::vector<Anchor> list;
  for (int i = 0; i < 8; ++i) list.push_back({std::to_string(i), Vec3(3.0 * i, 2.0 * (i % 2), 2.5), 0});
  const AnchorSet anchors(list);
  Epoch e;
  e.ranges.push_back({.anchor = 5, .range = 4.0});
  e.tdoas.push_back({.anchor_a = 2, .anchor_b = 5, .ddiff = 0.5});  // d = r_5 − r_2 + b_5 − b_2
  e.aoas.push_back({.sensor = 5, .azimuth = 0.3, .elevation = 1.2});
  ObsList rows;
  collect_observations(e, anchors, NoiseModel{}, rows);
  ASSERT_EQ(rows.n, 4);
  const ScalarObs& range = rows.rows[0];
  const ScalarObs& tdoa = rows.rows[1];
  const ScalarObs& az = rows.rows[2];
  EXPECT_DOUBLE_EQ(bias_of(range, s, s.x), 0.3);
  EXPECT_DOUBLE_EQ(bias_of(tdoa, s, s.x), 0.2);
  EXPECT_DOUBLE_EQ(bias_of(az, s, s.x), 0.0);
  StateRow h = StateRow::Zero(s.size());
  add_bias_jacobian(tdoa, s, h);
  EXPECT_DOUBLE_EQ(h(6 + 5), 1.0);
  EXPECT_DOUBLE_EQ(h(6 + 2), -1.0);
  EXPECT_DOUBLE_EQ(h.head(6).norm() + h.segment(6, 2).norm() + h.segment(9, 2).norm() + h.tail(2).norm(),
                   0.0);
  // Out of range: refused, state untouched.
  TrackState t = kinematic_state();
  EXPECT_FALSE(add_bias_states(t, kMaxBiasStates + 1, o, nullptr));
  EXPECT_EQ(t.size(), 6);
}

TEST(AnchorBias, PredictionWalksTheBiasesAndKeepsThem) {
  TrackState s = kinematic_state();
  ASSERT_TRUE(add_bias_states(s, 4, {0.2, 0.01}, nullptr));
  s.x(6) = 0.05;
  MotionModel m;
  predict(s, m, 2.0);
  EXPECT_DOUBLE_EQ(s.x(6), 0.05);
  EXPECT_NEAR(s.P(6, 6), 0.04 + 0.02, 1e-15);
  EXPECT_NEAR(s.P(0, 0), 0.01 + 4.0 * 1.0 + m.spectral_density * 8.0 / 3.0,
              1e-12);  // kinematic part as before
}

TEST(AnchorBias, ReinitialisationCarriesTheBiasesOver) {
  TrackState old = kinematic_state();
  ASSERT_TRUE(add_bias_states(old, 4, {0.2, 0.0}, nullptr));
  old.x(6 + 1) = -0.12;
  old.P(6 + 1, 6 + 1) = 0.001;
  TrackState fresh = kinematic_state();
  ASSERT_TRUE(add_bias_states(fresh, 4, {0.2, 0.0}, &old));
  EXPECT_DOUBLE_EQ(fresh.x(6 + 1), -0.12);
  EXPECT_DOUBLE_EQ(fresh.P(6 + 1, 6 + 1), 0.001);
  EXPECT_DOUBLE_EQ(fresh.P(6, 6), 0.04);
}

// A TDOA flight (circle, 10 Hz, each epoch the ring of pairs i → i+1 and the pairs i → i+4) where
// anchor 7 reads 0.15 m long and anchor 6 0.10 m short, as UTIL's anchors do.
std::string fmt_double(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9f", v);
  return b;
}

struct FlightResult {
  double rmse = 0.0;
  TrackState last;
};

FlightResult fly(FilterKind filter, bool with_bias, uint64_t seed) {
  const AnchorSet a = room();
  const double bias[8] = {0, 0, 0, 0, 0, 0, -0.10, 0.15};
  TrackerOptions o;
  o.filter = filter;
  o.accel_density = 0.1;
  o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;
  if (with_bias) o.bias = {0.2, 0.0};
  Tracker tracker(o, a);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, 0.05);
  double sq = 0.0;
  int count = 0;
  for (int k = 0; k < 1200; ++k) {
    const double t = 0.1 * k;
    const Vec3 p(5 + 2.5 * std::cos(0.4 * t), 4 + 2.0 * std::sin(0.4 * t), 1.2 + 0.6 * std::sin(0.25 * t));
    Epoch e;
    e.t = t;
    e.tag = "0";
    for (int i = 0; i < 8; ++i)
      for (int j : {(i + 1) % 8, (i + 4) % 8}) {
        if (j < i && j == (i + 4) % 8) continue;  // each cross pair once
        const double d = (p - a.position(j)).norm() - (p - a.position(i)).norm() + bias[j] - bias[i] + n(rng);
        e.tdoas.push_back({i, j, d, 0.05, 1.0, kNaN});
      }
    const TrackOutput out = tracker.process(e);
    if (out.event != TrackEvent::kFix || k < 600) continue;  // score the second half
    sq += (out.fix.p - p).squaredNorm();
    ++count;
  }
  return {std::sqrt(sq / std::max(count, 1)), tracker.state()};
}

class AnchorBiasFlight : public ::testing::TestWithParam<FilterKind> {};

TEST_P(AnchorBiasFlight, TheFilterLearnsTheBiasesAndTracksBetter) {
  const FlightResult plain = fly(GetParam(), false, 11), biased = fly(GetParam(), true, 11);
  RecordProperty("rmse_plain", fmt_double(plain.rmse));
  RecordProperty("rmse_with_biases", fmt_double(biased.rmse));
  EXPECT_LT(biased.rmse, 0.6 * plain.rmse) << "plain " << plain.rmse << " with biases " << biased.rmse;
  // Biases are learned up to their common mode (TDOAs see differences only).
  const TrackState& s = biased.last;
  ASSERT_EQ(s.n_bias, 8);
  const double common = s.x.segment(s.bias_at, 8).mean();
  const double truth_common = (0.15 - 0.10) / 8.0;
  EXPECT_NEAR(s.x(s.bias_at + 7) - common, 0.15 - truth_common, 0.03);
  EXPECT_NEAR(s.x(s.bias_at + 6) - common, -0.10 - truth_common, 0.03);
  EXPECT_NEAR(s.x(s.bias_at + 0) - common, 0.0 - truth_common, 0.03);
}

INSTANTIATE_TEST_SUITE_P(EkfAndUkf, AnchorBiasFlight, ::testing::Values(FilterKind::kEkf, FilterKind::kUkf));

}  // namespace
}  // namespace rtls::track
