// Frame helpers of the calibration gauge (see anchor_calibration.hpp).
#include "calib/gauge_frame.hpp"

#include <Eigen/Dense>

#include "rtls/calib/anchor_calibration.hpp"

namespace rtls::calib {

// Rigid (reflection allowed) least-squares map of src onto dst: the MDS start has no handedness.
void align_to_points(Eigen::MatrixX3d& x, const std::vector<int>& idx, const std::vector<Vec3>& dst) {
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (size_t k = 0; k < idx.size(); ++k) {
    cs += x.row(idx[k]).transpose();
    cd += dst[k];
  }
  cs /= static_cast<double>(idx.size());
  cd /= static_cast<double>(idx.size());
  Mat3 h = Mat3::Zero();
  for (size_t k = 0; k < idx.size(); ++k) h += (x.row(idx[k]).transpose() - cs) * (dst[k] - cd).transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 r = svd.matrixV() * svd.matrixU().transpose();
  for (Eigen::Index i = 0; i < x.rows(); ++i) x.row(i) = (r * (x.row(i).transpose() - cs) + cd).transpose();
}

// Frame with z along `up` (unit), origin below/at anchor o, +X towards x_axis, plane at y > 0.
void to_frame(Eigen::MatrixX3d& x, const Vec3& up, double z_origin, int o, int ax, int pl) {
  const Vec3 xo = x.row(o).transpose();
  Vec3 ex = x.row(ax).transpose() - xo;
  ex -= up * up.dot(ex);
  ex.normalize();
  const Vec3 ey = up.cross(ex);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Vec3 d = x.row(i).transpose() - xo;
    x.row(i) = Vec3(d.dot(ex), d.dot(ey), d.dot(up) + z_origin).transpose();
  }
  if (x(pl, 1) < 0) x.col(1) *= -1.0;
}

std::vector<Vec3> to_free_gauge(std::span<const Vec3> positions, int origin, int x_axis, int plane) {
  Eigen::MatrixX3d x(static_cast<Eigen::Index>(positions.size()), 3);
  for (size_t i = 0; i < positions.size(); ++i)
    x.row(static_cast<Eigen::Index>(i)) = positions[i].transpose();
  const Vec3 o = positions[origin];
  Vec3 up = (positions[x_axis] - o).cross(positions[plane] - o).normalized();
  to_frame(x, up, 0.0, origin, x_axis, plane);
  if (x.col(2).sum() < 0) x.col(2) *= -1.0;
  std::vector<Vec3> out;
  for (Eigen::Index i = 0; i < x.rows(); ++i) out.push_back(x.row(i).transpose());
  return out;
}

}  // namespace rtls::calib
