// Assembly of the per-axis CV / CA blocks into the interleaved-by-block state layout of state.hpp:
// element (i, j) of an axis block lands at (i·dims + axis, j·dims + axis).
#include "rtls/track/motion_model.hpp"

#include <algorithm>

namespace rtls::track {
namespace {

double axis_density(const MotionModel& m, int axis) {
  return axis == 2 ? m.spectral_density * m.z_factor : m.spectral_density;
}

template <typename Fn>
void scatter(const MotionModel& m, double dt, StateMat& out, Fn pick) {
  const int n = m.state_size(), d = m.dims, k = m.order();
  out.setZero(n, n);
  for (int axis = 0; axis < d; ++axis) {
    const double q = axis_density(m, axis);
    if (k == 2) {
      Eigen::Matrix2d f, qd;
      cv_axis(dt, q, f, qd);
      const Eigen::Matrix2d& b = pick(f, qd);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) out(i * d + axis, j * d + axis) = b(i, j);
    } else {
      Eigen::Matrix3d f, qd;
      ca_axis(dt, q, f, qd);
      const Eigen::Matrix3d& b = pick(f, qd);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) out(i * d + axis, j * d + axis) = b(i, j);
    }
  }
}

}  // namespace

void transition(const MotionModel& m, double dt, StateMat& f) {
  scatter(
      m, dt, f, [](const auto& ff, const auto&) -> const auto& { return ff; });
}

void process_noise(const MotionModel& m, double dt, StateMat& q) {
  scatter(
      m, dt, q, [](const auto&, const auto& qq) -> const auto& { return qq; });
}

void state_transition(const MotionModel& m, const TrackState& s, double dt, StateMat& f, StateMat& q) {
  transition(m, dt, f);
  process_noise(m, dt, q);
  if (s.n_bias == 0) return;
  // Anchor biases: identity transition, random walk.
  const int k = static_cast<int>(f.rows()), n = s.size();
  const StateMat fk = f, qk = q;
  f.setIdentity(n, n);
  q.setZero(n, n);
  f.topLeftCorner(k, k) = fk;
  q.topLeftCorner(k, k) = qk;
  for (int i = k; i < n; ++i) q(i, i) = s.bias_walk * dt;
}

void predict(TrackState& s, const MotionModel& m, double dt) {
  if (dt <= 0.0) return;
  StateMat f, q;
  state_transition(m, s, dt, f, q);
  s.x = f * s.x;
  StateMat fp = f * s.P;
  s.P.noalias() = fp * f.transpose();
  s.P += q;
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  s.t += dt;
}

TrackState initial_state(const MotionModel& m, double t, const Vec3& p, const Mat3& pos_cov, double sigma_v,
                         double sigma_a) {
  TrackState s;
  const int n = m.state_size(), d = m.dims;
  s.dims = d;
  s.t = t;
  s.fixed_z = p.z();
  s.x.setZero(n);
  s.x.head(d) = p.head(d);
  s.P.setZero(n, n);
  s.P.topLeftCorner(d, d) = pos_cov.topLeftCorner(d, d);
  for (int i = 0; i < d; ++i) {
    // A floor keeps P positive definite when the one-shot covariance is (nearly) singular.
    s.P(i, i) = std::max(s.P(i, i), 1e-6);
    s.P(d + i, d + i) = sigma_v * sigma_v;
    if (m.order() == 3) s.P(2 * d + i, 2 * d + i) = sigma_a * sigma_a;
  }
  s.initialised = true;
  return s;
}

}  // namespace rtls::track
