// Constant acceleration (white-noise jerk, Wiener process acceleration) per axis:
//   F = [1 T T²/2; 0 1 T; 0 0 1],  Q = q [T⁵/20 T⁴/8 T³/6; T⁴/8 T³/3 T²/2; T³/6 T²/2 T].
#include "rtls/track/motion_model.hpp"

namespace rtls::track {

void ca_axis(double dt, double q, Eigen::Matrix3d& f, Eigen::Matrix3d& qd) {
  const double t2 = dt * dt, t3 = t2 * dt, t4 = t3 * dt, t5 = t4 * dt;
  f << 1.0, dt, t2 / 2.0, 0.0, 1.0, dt, 0.0, 0.0, 1.0;
  qd << t5 / 20.0, t4 / 8.0, t3 / 6.0,  //
      t4 / 8.0, t3 / 3.0, t2 / 2.0,     //
      t3 / 6.0, t2 / 2.0, dt;
  qd *= q;
}

}  // namespace rtls::track
