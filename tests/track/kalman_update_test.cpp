// Exact cases of the shared updates: the KF against batch least squares, sequential scalar rows
// against the batched update, UKF against EKF on a mildly nonlinear range update, UKF weights.
#include "rtls/track/kalman_update.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdlib>

#include "rtls/track/anchor_bias.hpp"
#include "rtls/track/motion_model.hpp"
#include "rtls/track/ukf.hpp"

namespace rtls::track {
namespace {

TEST(KalmanUpdate, KfOnAConstantVelocityLineEqualsBatchLeastSquares) {
  // q = 0: the track is exactly x(t) = x0 + v t, so the KF must reproduce the weighted batch LS fit
  // of (x0, v) per axis, prior included as a pseudo-measurement.
  MotionModel m;
  m.kind = MotionKind::kConstantVelocity;
  m.dims = 2;
  m.spectral_density = 0.0;
  const double p0 = 100.0, pv = 10.0;
  TrackState s = initial_state(m, 0.0, Vec3(0, 0, 0), Mat3::Identity() * p0, std::sqrt(pv), 0.0);
  const double ts[] = {0.0, 0.1, 0.25, 0.3, 0.7, 1.1};
  const double zx[] = {1.02, 1.21, 1.49, 1.62, 2.38, 3.21};
  const double zy[] = {-0.5, -0.47, -0.46, -0.42, -0.35, -0.28};
  const double rx = 0.01, ry = 0.04;
  Mat3 R = Mat3::Zero();
  R(0, 0) = rx;
  R(1, 1) = ry;
  for (int i = 0; i < 6; ++i) {
    predict(s, m, ts[i] - s.t);
    ASSERT_TRUE(position_update(s, Vec3(zx[i], zy[i], 0), R));
  }
  // Batch, per axis, in terms of (p at t_last, v): p_i = p_last + v (t_i − t_last).
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    const double T = ts[5];
    // Prior at t = 0 on (p0, v): p(0) = p_last − v T.
    Eigen::Matrix2d prior_j;
    prior_j << 1, -T, 0, 1;
    info += prior_j.transpose() * Eigen::Vector2d(1 / p0, 1 / pv).asDiagonal() * prior_j;
    for (int i = 0; i < 6; ++i) {
      const Eigen::RowVector2d j(1.0, ts[i] - T);
      const double r = axis == 0 ? rx : ry;
      info += j.transpose() * j / r;
      rhs += j.transpose() * (axis == 0 ? zx[i] : zy[i]) / r;
    }
    const Eigen::Vector2d sol = info.ldlt().solve(rhs);
    const Eigen::Matrix2d cov = info.inverse();
    EXPECT_NEAR(s.x(axis), sol(0), 1e-10);
    EXPECT_NEAR(s.x(2 + axis), sol(1), 1e-10);
    EXPECT_NEAR(s.P(axis, axis), cov(0, 0), 1e-12);
    EXPECT_NEAR(s.P(2 + axis, 2 + axis), cov(1, 1), 1e-12);
  }
}

TrackState some_state() {
  MotionModel m;
  m.kind = MotionKind::kConstantAcceleration;
  m.dims = 3;
  TrackState s = initial_state(m, 0.0, Vec3(1, 2, 1.5), Mat3::Identity() * 0.3, 0.8, 1.5);
  s.P(0, 1) = s.P(1, 0) = 0.05;
  s.P(0, 3) = s.P(3, 0) = 0.02;
  return s;
}

// A well-conditioned state of 14 (a CA state plus five anchor biases) with a dense, random P.
TrackState dense_state(unsigned seed) {
  std::srand(seed);
  TrackState s;
  const int n = 14;
  s.x = StateVec::Random(n);
  const StateMat m = StateMat::Random(n, n);
  s.P = m * m.transpose() + StateMat::Identity(n, n);
  return s;
}

TEST(KalmanUpdate, ScalarUpdateIsTheFullJosephForm) {
  // scalar_update applies I − k h as a rank-one correction; the result must be the textbook
  // (I − k h) P (I − k h)ᵀ + r k kᵀ with the matrices formed in full.
  for (unsigned seed = 1; seed <= 5; ++seed) {
    TrackState s = dense_state(seed);
    const int n = s.size();
    const StateRow h = StateRow::Random(n);
    const double nu = 0.3, r = 0.04;
    const Eigen::MatrixXd p = s.P;
    const Eigen::VectorXd k = p * h.transpose() / ((h * p * h.transpose())(0, 0) + r);
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n) - k * h;
    const Eigen::MatrixXd expected = a * p * a.transpose() + r * k * k.transpose();
    const Eigen::VectorXd x_expected = s.x + k * nu;
    scalar_update(s, h, nu, r);
    EXPECT_LT((s.P - expected).norm(), 1e-12 * expected.norm()) << "seed " << seed;
    EXPECT_LT((s.x - x_expected).norm(), 1e-12 * x_expected.norm()) << "seed " << seed;
    EXPECT_EQ((s.P - s.P.transpose()).norm(), 0.0);
  }
}

TEST(KalmanUpdate, BatchUpdateIsTheFullJosephForm) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    TrackState s = dense_state(seed);
    const int n = s.size(), m = 3;
    const ObsMat h = ObsMat::Random(m, n);
    const RowsVec nu = RowsVec::Random(m),
                  r = RowsVec::Constant(m, 0.01) + RowsVec::Random(m).cwiseAbs() * 0.05;
    const Eigen::MatrixXd p = s.P, hh = h, rr = r.asDiagonal();
    const Eigen::MatrixXd k = p * hh.transpose() * (hh * p * hh.transpose() + rr).inverse();
    const Eigen::MatrixXd a = Eigen::MatrixXd::Identity(n, n) - k * hh;
    const Eigen::MatrixXd expected = a * p * a.transpose() + k * rr * k.transpose();
    ASSERT_TRUE(batch_update(s, h, nu, r));
    EXPECT_LT((s.P - expected).norm(), 1e-11 * expected.norm()) << "seed " << seed;
  }
}

TEST(KalmanUpdate, ScalarRowsInSequenceEqualTheBatchedUpdate) {
  // Linear measurements (EKF = KF): rows of a fixed H with diagonal noise.
  TrackState a = some_state(), b = some_state();
  ObsMat h = ObsMat::Zero(4, 9);
  h.row(0).head(3) << 1, 0, 0;
  h.row(1).head(3) << 0.6, 0.8, 0;
  h.row(2).head(3) << 0, 0.3, -0.9;
  h(3, 4) = 1.0;  // a velocity measurement
  RowsVec nu(4), r(4);
  nu << 0.3, -0.1, 0.2, 0.05;
  r << 0.01, 0.04, 0.02, 0.09;
  // Sequential rows see the innovation against the updated state: ν_i − h_i (x_now − x_prior).
  const StateVec x0 = a.x;
  for (int i = 0; i < 4; ++i) {
    const StateRow hi = h.row(i);
    scalar_update(a, hi, nu(i) - hi.dot(a.x - x0), r(i));
  }
  ASSERT_TRUE(batch_update(b, h, nu, r));
  EXPECT_LT((a.x - b.x).norm(), 1e-12);
  EXPECT_LT((a.P - b.P).norm(), 1e-12);
  EXPECT_TRUE(covariance_ok(a));
}

TEST(Ukf, WeightsOfTheDissertationDefaultsAreHugeAndOfOppositeSign) {
  // positioning-algorithms.md RC-7: α = 1e-3, β = 2, κ = 0.
  for (int n : {4, 6, 9}) {
    const UkfWeights w = ukf_weights({1e-3, 2.0, 0.0}, n);
    EXPECT_NEAR(w.wm0, -999999.0, 1e-3);
    EXPECT_NEAR(w.wc0, -999996.000001, 1e-3);
    EXPECT_NEAR(w.wi, 1.0 / (2e-6 * n), 1e-6 / (2e-6 * n));
    EXPECT_NEAR(w.wm0 + 2 * n * w.wi, 1.0, 1e-6);
  }
  const UkfWeights d = ukf_weights({}, 6);  // our default α = 1, β = 2, κ = 0
  EXPECT_DOUBLE_EQ(d.wm0, 0.0);
  EXPECT_DOUBLE_EQ(d.wc0, 2.0);
  EXPECT_DOUBLE_EQ(d.wi, 1.0 / 12.0);
}

TEST(Ukf, PredictsEveryKindWithItsAnchorBiasesAtTheSigmaPoints) {
  // A tight prior: ẑ is then the model plus the bias at the state, row by row, for ranges, TDOAs
  // (b_B − b_A) and the angle rows (no bias).
  AnchorSet anchors({{"a", {10, 0, 3}, 0}, {"b", {0, 12, 3}, 0}, {"c", {-9, -6, 2}, 0}});
  MotionModel mm;
  mm.dims = 3;
  TrackState s = initial_state(mm, 0.0, Vec3(1, 2, 1.5), Mat3::Identity() * 1e-10, 1e-5, 1e-5);
  ASSERT_TRUE(add_bias_states(s, 3, AnchorBiasOptions{.sigma = 1e-5}, nullptr));
  s.x.tail(3) << 0.10, -0.25, 0.40;
  Epoch epoch;
  epoch.ranges.push_back({.anchor = 0, .range = 9.0, .sigma = 0.05});
  epoch.tdoas.push_back({.anchor_a = 1, .anchor_b = 2, .ddiff = 1.0, .sigma = 0.05});
  epoch.aoas.push_back({.sensor = 2, .azimuth = 0.5, .elevation = 1.4, .sigma = 0.02});
  ObsList list;
  collect_observations(epoch, anchors, NoiseModel{}, list);
  ASSERT_EQ(list.n, 4);
  UnscentedPrediction up;
  unscented_predict(s, {}, anchors, list.rows.data(), list.n, up);
  ASSERT_TRUE(up.ok);
  const double expected_bias[4] = {0.10, 0.40 - (-0.25), 0.0, 0.0};
  for (int i = 0; i < list.n; ++i) {
    const ScalarObs& o = list.rows[static_cast<size_t>(i)];
    const auto pr = predict_obs(o, anchors, s.position());
    EXPECT_NEAR(bias_of(o, s, s.x), expected_bias[i], 1e-15) << "row " << i;
    EXPECT_NEAR(up.z_hat(i), pr.value + expected_bias[i], 1e-6) << "row " << i;
  }
}

TEST(Ukf, MatchesTheEkfOnAMildlyNonlinearRangeUpdate) {
  // Anchors 40–60 m away and a 5 cm prior: the range is nearly linear over the sigma points.
  AnchorSet anchors({{"a", {40, 0, 3}, 0}, {"b", {0, 50, 3}, 0}, {"c", {-45, -30, 8}, 0}});
  TrackState s = some_state();
  s.P.topLeftCorner(3, 3) = Mat3::Identity() * 0.0025;
  const Vec3 truth(1.04, 1.97, 1.52);
  Epoch epoch;
  for (int i = 0; i < 3; ++i)
    epoch.ranges.push_back({.anchor = i, .range = (truth - anchors.position(i)).norm(), .sigma = 0.05});
  ObsList list;
  collect_observations(epoch, anchors, NoiseModel{}, list);
  ASSERT_EQ(list.n, 3);
  const ScalarObs* rows = list.rows.data();
  TrackState e = s, u = s;
  const StateVec x0 = e.x;
  for (int i = 0; i < 3; ++i) {
    const auto pr = predict_obs(rows[i], anchors, e.position());
    StateRow h = StateRow::Zero(9);
    h.head(3) = pr.jacobian;
    // Batch-equivalent sequential EKF: linearised once at the prior.
    const auto p0 = predict_obs(rows[i], anchors, Vec3(x0(0), x0(1), x0(2)));
    StateRow h0 = StateRow::Zero(9);
    h0.head(3) = p0.jacobian;
    scalar_update(e, h0, rows[i].z - p0.value - h0.dot(e.x - x0), 0.0025);
  }
  UnscentedPrediction up;
  unscented_predict(u, {}, anchors, rows, 3, up);
  ASSERT_TRUE(up.ok);
  RowsVec r = RowsVec::Constant(3, 0.0025);
  const bool use[3] = {true, true, true};
  ASSERT_TRUE(unscented_update(u, up, r, use));
  EXPECT_LT((e.position() - u.position()).norm(), 2e-4);
  EXPECT_LT((e.P - u.P).norm(), 1e-5);
}

}  // namespace
}  // namespace rtls::track
