#include "rtls/quality/anchor_uncertainty.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "rtls/models/linear_system.hpp"

namespace rtls::quality {

AnchorUncertaintyBound crlb_with_anchor_uncertainty(const AnchorSet& anchors, const MeasurementView& m,
                                                    const Vec3& p, const NoiseModel& noise,
                                                    std::span<const Mat3> anchor_cov, int dims) {
  AnchorUncertaintyBound out;
  out.known = crlb(anchors, m, p, noise, dims);
  if (static_cast<int>(anchor_cov.size()) != anchors.size()) {
    out.with_anchors.status = CrlbStatus::kInvalidInput;
    out.with_anchors.message = "one anchor covariance per anchor is needed";
    return out;
  }
  if (!out.known.ok()) {
    out.with_anchors = out.known;
    return out;
  }
  models::LinearSystem sys;
  models::linearize(anchors, m, p, sys);
  RowsSquare qb;
  models::noise_covariance(m, noise, qb);
  const int rows = sys.rows, na = 3 * anchors.size();
  const Eigen::MatrixXd jp = sys.jacobian.topRows(rows);
  const Eigen::MatrixXd q = qb.topLeftCorner(rows, rows);
  Eigen::MatrixXd ja;
  models::anchor_jacobian(anchors, m, p, ja);
  Eigen::MatrixXd sa = Eigen::MatrixXd::Zero(na, na);
  for (int i = 0; i < anchors.size(); ++i) sa.block<3, 3>(3 * i, 3 * i) = anchor_cov[static_cast<size_t>(i)];
  const Eigen::MatrixXd qa = q + ja * sa * ja.transpose();
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> qa_inv(qa), q_inv(q);
  const Mat3 fa = jp.transpose() * qa_inv.solve(jp);
  out.with_anchors = crlb_from_fisher(fa, dims);
  const Eigen::MatrixXd g = jp.transpose() * q_inv.solve(ja);  // 3 × na
  const Mat3 extra = out.known.cov * (g * sa * g.transpose()) * out.known.cov;
  out.exact_assumed_cov = out.known.cov + extra;
  if (dims == 2) {
    out.exact_assumed_cov.row(2).setZero();
    out.exact_assumed_cov.col(2).setZero();
  }
  out.exact_assumed_rms = std::sqrt(out.exact_assumed_cov.trace());
  return out;
}

}  // namespace rtls::quality
