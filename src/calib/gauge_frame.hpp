// Internal: the frame operations behind the calibration gauge (anchor_calibration.hpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::calib {

/// Rigid least-squares map (reflection allowed: an MDS start has no handedness) of the rows idx of x
/// onto dst, applied to every row.
void align_to_points(Eigen::MatrixX3d& x, const std::vector<int>& idx, const std::vector<Vec3>& dst);

/// Re-expresses x in the frame with z along up (unit), z = z_origin at anchor o, +X towards x_axis
/// (horizontal component), and the plane anchor at y > 0.
void to_frame(Eigen::MatrixX3d& x, const Vec3& up, double z_origin, int o, int x_axis, int plane);

}  // namespace rtls::calib
