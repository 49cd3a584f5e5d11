// The RTS smoother: on a linear-Gaussian CV track with position fixes it must equal the batch
// (all-data) least-squares solution exactly, covariances included; through the tracker it must beat
// the filter on a simulated range track and never smooth across a restart.
#include "rtls/track/rts_smoother.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "rtls/engine/tracking.hpp"
#include "rtls/track/kalman_update.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

TEST(RtsSmoother, EqualsTheBatchSolutionOfALinearGaussianTrack) {
  MotionModel m;
  m.dims = 2;
  m.spectral_density = 0.4;
  const int n = 4, steps_n = 25;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::uniform_real_distribution<double> gap(0.05, 0.4);  // irregular steps, as in real logs
  const Mat3 r = Mat3::Identity() * 0.01;

  Mat3 p0 = Mat3::Identity() * 0.25;
  TrackState s = initial_state(m, 0.0, Vec3(1.0, 2.0, 0.0), p0, 1.0, 2.0);
  s.fixed_z = 0.0;
  std::vector<SmootherStep> steps;
  steps.push_back({0.0, s.x, s.x, s.P, s.P, true});
  std::vector<double> dts{0.0};
  std::vector<Eigen::Vector2d> z{Eigen::Vector2d::Zero()};
  for (int k = 1; k < steps_n; ++k) {
    const double dt = gap(rng);
    predict(s, m, dt);
    SmootherStep st{dt, s.x, {}, s.P, {}, false};
    const Eigen::Vector2d zk(1.0 + 0.5 * s.t + noise(rng), 2.0 - 0.3 * s.t + noise(rng));
    ASSERT_TRUE(position_update(s, Vec3(zk.x(), zk.y(), 0.0), r));
    st.x_upd = s.x;
    st.p_upd = s.P;
    steps.push_back(st);
    dts.push_back(dt);
    z.push_back(zk);
  }
  std::vector<SmoothedState> out;
  TrackState shape = s;
  rts_smooth(steps, m, shape, out);
  ASSERT_EQ(out.size(), steps.size());

  // Batch: information form over all states x_0 … x_{N−1}.
  const int big = n * steps_n;
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(big, big);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(big);
  const Eigen::MatrixXd p0inv = Eigen::MatrixXd(steps[0].p_upd).inverse();
  info.block(0, 0, n, n) += p0inv;
  rhs.segment(0, n) += p0inv * Eigen::VectorXd(steps[0].x_upd);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2, n);
  h(0, 0) = h(1, 1) = 1.0;
  const Eigen::MatrixXd rinv = Eigen::MatrixXd::Identity(2, 2) / 0.01;
  for (int k = 1; k < steps_n; ++k) {
    StateMat f, q;
    transition(m, dts[static_cast<size_t>(k)], f);
    process_noise(m, dts[static_cast<size_t>(k)], q);
    const Eigen::MatrixXd qinv = Eigen::MatrixXd(q).inverse();
    // (x_k − F x_{k−1})ᵀ Q⁻¹ (x_k − F x_{k−1}) with the stacked operator [−F  I].
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, big);
    a.block(0, n * (k - 1), n, n) = -Eigen::MatrixXd(f);
    a.block(0, n * k, n, n) = Eigen::MatrixXd::Identity(n, n);
    info += a.transpose() * qinv * a;
    info.block(n * k, n * k, n, n) += h.transpose() * rinv * h;
    rhs.segment(n * k, n) += h.transpose() * rinv * z[static_cast<size_t>(k)];
  }
  const Eigen::VectorXd xb = info.ldlt().solve(rhs);
  const Eigen::MatrixXd cov = info.inverse();
  for (int k = 0; k < steps_n; ++k) {
    const auto& o = out[static_cast<size_t>(k)];
    EXPECT_LT((Eigen::VectorXd(o.x) - xb.segment(n * k, n)).norm(), 1e-9) << k;
    EXPECT_LT((Eigen::MatrixXd(o.P) - cov.block(n * k, n * k, n, n)).norm(), 1e-9) << k;
  }
  // The last step is the filter's own (nothing after it); earlier ones are strictly more certain.
  EXPECT_LT((Eigen::VectorXd(out.back().x) - Eigen::VectorXd(steps.back().x_upd)).norm(), 1e-15);
  EXPECT_LT(out[10].P.trace(), steps[10].p_upd.trace());
}

TEST(RtsSmoother, NothingIsSmoothedAcrossARestart) {
  MotionModel m;
  m.dims = 2;
  TrackState s = initial_state(m, 0.0, Vec3(0, 0, 0), Mat3::Identity(), 1.0, 1.0);
  std::vector<SmootherStep> steps;
  steps.push_back({0.0, s.x, s.x, s.P, s.P, true});
  TrackState far = initial_state(m, 5.0, Vec3(40, 40, 0), Mat3::Identity() * 0.01, 1.0, 1.0);
  steps.push_back({5.0, far.x, far.x, far.P, far.P, true});
  std::vector<SmoothedState> out;
  rts_smooth(steps, m, s, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(Eigen::VectorXd(out[0].x), Eigen::VectorXd(s.x));  // not pulled towards (40, 40)
}

using test::room;

TEST(RtsSmoother, TheTrackingPipelineSmoothsBetterThanItFilters) {
  const AnchorSet a = room();
  std::vector<Vec3> truth;
  const std::vector<Epoch> epochs = test::circling_tag(a, 5, truth);
  TrackerOptions o;
  o.accel_density = 0.1;
  auto run = [&](bool smooth, std::vector<Fix>& fixes) {
    o.record_steps = smooth;
    return engine::track_epochs(
        epochs, a, o, [&](const Fix& f) { fixes.push_back(f); }, nullptr);
  };
  std::vector<Fix> filtered, smoothed;
  run(false, filtered);
  const auto stats = run(true, smoothed);
  ASSERT_EQ(smoothed.size(), filtered.size());
  ASSERT_EQ(smoothed.size(), truth.size());
  EXPECT_GE(stats.totals.reinit_outage, 1);
  double ef = 0.0, es = 0.0;
  for (size_t k = 0; k < truth.size(); ++k) {
    EXPECT_NE(smoothed[k].flags & fix_flag::kSmoothed, 0u);
    EXPECT_DOUBLE_EQ(smoothed[k].t, filtered[k].t);
    ef += (filtered[k].p - truth[k]).squaredNorm();
    es += (smoothed[k].p - truth[k]).squaredNorm();
    EXPECT_LE(smoothed[k].cov.trace(), filtered[k].cov.trace() * (1.0 + 1e-9)) << k;
  }
  EXPECT_LT(es, 0.6 * ef) << "filtered " << std::sqrt(ef / static_cast<double>(truth.size())) << " smoothed "
                          << std::sqrt(es / static_cast<double>(truth.size()));
}

}  // namespace
}  // namespace rtls::track
