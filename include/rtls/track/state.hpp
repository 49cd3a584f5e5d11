// The state of one tracked tag and the bounded matrix types the filters work in.
//
// State layout (the dissertation's "ordering 2"): position, then velocity, then (CA only)
// acceleration, each block `dims` long:
//   2D CV  [x y vx vy]                  3D CV  [x y z vx vy vz]
//   2D CA  [x y vx vy ax ay]            3D CA  [x y z vx vy vz ax ay az]
// In the 2D (fixed-height) mode the tag's z is `fixed_z` and not part of the state.
// Optional per-anchor bias states (anchor_bias.hpp) follow the kinematic block.
// Matrices have a compile-time maximum size, so predict and update never allocate.
#pragma once

#include <Eigen/Core>

#include "rtls/core/types.hpp"

namespace rtls::track {

inline constexpr int kMaxKinematic = 9;
inline constexpr int kMaxState = kMaxKinematic + 12;  ///< kinematic block + up to 12 anchor biases

using StateVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxState, 1>;
using StateMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxState, kMaxState>;
using StateRow = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxState>;

/// Index of the first element of a block: position block at 0, velocity at dims, acceleration at 2·dims.
inline constexpr int kPosBlock = 0;
inline constexpr int kVelBlock = 1;
inline constexpr int kAccBlock = 2;
inline constexpr int block_index(int block, int dims) { return block * dims; }

struct TrackState {
  StateVec x;            ///< see the layout above; SI units
  StateMat P;            ///< covariance of x
  double t = 0.0;        ///< s, time x and P refer to
  int dims = 3;          ///< 2 or 3 position components
  double fixed_z = 0.0;  ///< m, the tag's z in the 2D mode
  bool initialised = false;
  int bias_at = 0;         ///< index of the first anchor bias (= kinematic size) when n_bias > 0
  int n_bias = 0;          ///< number of anchor bias states (0 = none)
  double bias_walk = 0.0;  ///< m²/s, random-walk density of the biases

  int size() const { return static_cast<int>(x.size()); }
  int kinematic_size() const { return n_bias > 0 ? bias_at : size(); }
  /// Position as a 3-vector (z = fixed_z in 2D).
  Vec3 position() const { return dims == 3 ? Vec3(x(0), x(1), x(2)) : Vec3(x(0), x(1), fixed_z); }
  /// 3 × 3 position covariance; z row and column zero in 2D.
  Mat3 position_cov() const {
    Mat3 c = Mat3::Zero();
    c.topLeftCorner(dims, dims) = P.topLeftCorner(dims, dims);
    return c;
  }
};

}  // namespace rtls::track
