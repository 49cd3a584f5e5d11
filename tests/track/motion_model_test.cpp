#include "rtls/track/motion_model.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

namespace rtls::track {
namespace {

MotionModel model(MotionKind k, int dims, double q) {
  MotionModel m;
  m.kind = k;
  m.dims = dims;
  m.spectral_density = q;
  return m;
}

// Q(T) = ∫₀ᵀ e^{Aτ} G q Gᵀ e^{Aᵀτ} dτ by Simpson quadrature, independent of the closed forms.
template <int N>
Eigen::Matrix<double, N, N> numeric_q(double T, double q) {
  auto f_of = [](double t) {
    Eigen::Matrix<double, N, N> f = Eigen::Matrix<double, N, N>::Identity();
    for (int i = 0; i + 1 < N; ++i) f(i, i + 1) = t;
    if (N == 3) f(0, 2) = t * t / 2.0;
    return f;
  };
  Eigen::Matrix<double, N, 1> g = Eigen::Matrix<double, N, 1>::Zero();
  g(N - 1) = 1.0;
  const int steps = 2000;
  Eigen::Matrix<double, N, N> sum = Eigen::Matrix<double, N, N>::Zero();
  for (int i = 0; i <= steps; ++i) {
    const double t = T * i / steps;
    const double w = (i == 0 || i == steps) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const Eigen::Matrix<double, N, 1> fg = f_of(t) * g;
    sum += w * q * fg * fg.transpose();
  }
  return sum * T / (3.0 * steps);
}

TEST(MotionModel, CvAndCaProcessNoiseEqualTheIntegralOfTheContinuousModel) {
  for (double dt : {0.01, 0.1, 0.37, 2.5}) {
    Eigen::Matrix2d f2, q2;
    cv_axis(dt, 0.7, f2, q2);
    EXPECT_LT((q2 - numeric_q<2>(dt, 0.7)).norm(), 1e-9 * (1 + q2.norm())) << dt;
    Eigen::Matrix3d f3, q3;
    ca_axis(dt, 0.7, f3, q3);
    EXPECT_LT((q3 - numeric_q<3>(dt, 0.7)).norm(), 1e-9 * (1 + q3.norm())) << dt;
  }
}

TEST(MotionModel, TransitionAndNoiseComposeOverSplitSteps) {
  for (auto kind : {MotionKind::kConstantVelocity, MotionKind::kConstantAcceleration})
    for (int dims : {2, 3}) {
      const MotionModel m = model(kind, dims, 1.3);
      StateMat f1, f2, f12, q1, q2, q12;
      transition(m, 0.13, f1);
      transition(m, 0.29, f2);
      transition(m, 0.42, f12);
      process_noise(m, 0.13, q1);
      process_noise(m, 0.29, q2);
      process_noise(m, 0.42, q12);
      EXPECT_LT((f2 * f1 - f12).norm(), 1e-12);
      EXPECT_LT((f2 * q1 * f2.transpose() + q2 - q12).norm(), 1e-12);
      EXPECT_LT((q12 - q12.transpose()).norm(), 0.0 + 1e-15);
      Eigen::LLT<StateMat> llt(q12);
      EXPECT_EQ(llt.info(), Eigen::Success) << "continuous-model Q is positive definite";
    }
}

TEST(MotionModel, LayoutPutsEachAxisInItsBlock) {
  const MotionModel m = model(MotionKind::kConstantAcceleration, 3, 2.0);
  StateMat f, q;
  transition(m, 0.5, f);
  process_noise(m, 0.5, q);
  ASSERT_EQ(f.rows(), 9);
  // x ← x + T vx + T²/2 ax; the y row must not see x's velocity (the reference code's A(4,5) bug).
  EXPECT_DOUBLE_EQ(f(0, 3), 0.5);
  EXPECT_DOUBLE_EQ(f(0, 6), 0.125);
  EXPECT_DOUBLE_EQ(f(4, 7), 0.5);
  EXPECT_DOUBLE_EQ(f(4, 6), 0.0);
  EXPECT_DOUBLE_EQ(f(1, 3), 0.0);
  EXPECT_DOUBLE_EQ(q(2, 8), 2.0 * 0.125 / 6.0);
  EXPECT_DOUBLE_EQ(q(0, 1), 0.0);
}

TEST(MotionModel, PredictMovesWithTheVelocityAndGrowsTheCovariance) {
  const MotionModel m = model(MotionKind::kConstantVelocity, 2, 0.5);
  TrackState s = initial_state(m, 1.0, Vec3(1, 2, 0.5), Mat3::Identity() * 0.01, 1.0, 0.0);
  s.x(2) = 2.0;
  const double p00 = s.P(0, 0);
  predict(s, m, 0.25);
  EXPECT_DOUBLE_EQ(s.x(0), 1.5);
  EXPECT_DOUBLE_EQ(s.x(1), 2.0);
  EXPECT_DOUBLE_EQ(s.t, 1.25);
  EXPECT_NEAR(s.P(0, 0), p00 + 0.25 * 0.25 * 1.0 + 0.5 * std::pow(0.25, 3) / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.position().z(), 0.5);
}

}  // namespace
}  // namespace rtls::track
