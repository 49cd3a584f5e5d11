// Motion models: constant velocity (CV) and constant acceleration (CA), 2D and 3D, with the process
// noise discretised for the actual time step of each prediction (the real logs have gaps; a fixed
// T = 0.1 s is a known flaw of the dissertation's reference code).
//
// Continuous white-noise models (Bar-Shalom, Li, Kirubarajan §6.2–6.3), per axis:
//   CV: state [p v],   acceleration a(t) white with spectral density q  (m²/s³)
//       F = [1 T; 0 1],          Q = q [T³/3  T²/2; T²/2  T]
//   CA: state [p v a], jerk j(t) white with spectral density q          (m²/s⁵)
//       F = [1 T T²/2; 0 1 T; 0 0 1],
//       Q = q [T⁵/20 T⁴/8 T³/6; T⁴/8 T³/3 T²/2; T³/6 T²/2 T]
// These Q are positive definite for T > 0 (the dissertation's discrete Γσ²Γᵀ is rank 1 per axis) and
// compose exactly: Q(T1 + T2) = F(T2) Q(T1) F(T2)ᵀ + Q(T2).
#pragma once

#include <cstdint>

#include "rtls/track/state.hpp"

namespace rtls::track {

enum class MotionKind : uint8_t { kConstantVelocity, kConstantAcceleration };

struct MotionModel {
  MotionKind kind = MotionKind::kConstantVelocity;
  int dims = 3;  ///< 2 or 3
  /// Spectral density of the white acceleration (CV, m²/s³) or jerk (CA, m²/s⁵), per axis.
  double spectral_density = 1.0;
  /// Extra density for the z axis in 3D as a factor of spectral_density (vertical motion is often
  /// calmer than horizontal; 1 = isotropic).
  double z_factor = 1.0;

  int order() const { return kind == MotionKind::kConstantVelocity ? 2 : 3; }
  int state_size() const { return order() * dims; }
};

/// Per-axis blocks (order × order); the closed forms above. dt ≥ 0.
void cv_axis(double dt, double q, Eigen::Matrix2d& f, Eigen::Matrix2d& qd);
void ca_axis(double dt, double q, Eigen::Matrix3d& f, Eigen::Matrix3d& qd);

/// The full F(dt) and Q(dt) of the model in the state layout of state.hpp.
void transition(const MotionModel& m, double dt, StateMat& f);
void process_noise(const MotionModel& m, double dt, StateMat& q);

/// F(dt) and Q(dt) over the whole state s (kinematic block of the model, then any anchor bias states:
/// identity, random walk).
void state_transition(const MotionModel& m, const TrackState& s, double dt, StateMat& f, StateMat& q);
/// x ← F x, P ← F P Fᵀ + Q, t ← t + dt (dt = 0 leaves the state unchanged). P is symmetrised.
void predict(TrackState& s, const MotionModel& m, double dt);

/// A fresh state at position p (dims components used) with position covariance pos_cov, zero
/// velocity/acceleration with standard deviations sigma_v (m/s) and sigma_a (m/s²).
TrackState initial_state(const MotionModel& m, double t, const Vec3& p, const Mat3& pos_cov, double sigma_v,
                         double sigma_a);

}  // namespace rtls::track
