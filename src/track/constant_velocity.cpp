// Constant velocity (white-noise acceleration) per axis: F = [1 T; 0 1], Q = q [T³/3 T²/2; T²/2 T].
#include "rtls/track/motion_model.hpp"

namespace rtls::track {

void cv_axis(double dt, double q, Eigen::Matrix2d& f, Eigen::Matrix2d& qd) {
  const double t2 = dt * dt, t3 = t2 * dt;
  f << 1.0, dt, 0.0, 1.0;
  qd << t3 / 3.0, t2 / 2.0, t2 / 2.0, dt;
  qd *= q;
}

}  // namespace rtls::track
