// Value types shared by every layer: fixed-size Eigen vectors and the bounded "rows" matrices that the
// solvers stack measurements into. Rows matrices have a compile-time maximum size, so building and
// solving a system never touches the heap (the hot path of the engine is allocation-free).
#pragma once

#include <Eigen/Core>
#include <limits>

namespace rtls {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Row3 = Eigen::RowVector3d;

/// Most measurements one epoch may hold (ranges + TDOAs + AoAs); an AoA contributes two rows.
inline constexpr int kMaxMeasurements = 48;
/// Most scalar rows of a stacked system.
inline constexpr int kMaxRows = 2 * kMaxMeasurements;

/// Stacked Jacobian (rows × Cols), bounded size, no heap.
template <int Cols>
using RowsMat = Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::RowMajor, kMaxRows, Cols>;
/// Stacked residual / measurement vector, bounded size, no heap.
using RowsVec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxRows, 1>;
/// Square matrix over rows (noise covariance of a stacked system), bounded size, no heap.
using RowsSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, kMaxRows>;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline Vec3 nan_vec3() { return Vec3::Constant(kNaN); }
inline Mat3 nan_mat3() { return Mat3::Constant(kNaN); }

}  // namespace rtls
