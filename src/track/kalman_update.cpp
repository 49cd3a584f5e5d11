#include "rtls/track/kalman_update.hpp"

#include <Eigen/Cholesky>

namespace rtls::track {

double innovation_variance(const TrackState& s, const StateRow& h, double r) {
  return (h * s.P * h.transpose())(0, 0) + r;
}

void scalar_update(TrackState& s, const StateRow& h, double nu, double r) {
  const int n = s.size();
  const StateVec ph = s.P * h.transpose();
  const double S = h.dot(ph) + r;
  const StateVec k = ph / S;
  s.x += k * nu;
  StateMat a = StateMat::Identity(n, n);
  a.noalias() -= k * h;
  StateMat ap = a * s.P;
  s.P.noalias() = ap * a.transpose();
  s.P.noalias() += (r * k) * k.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
}

bool batch_update(TrackState& s, const ObsMat& h, const RowsVec& nu, const RowsVec& r_diag) {
  const int n = s.size(), m = static_cast<int>(h.rows());
  if (m == 0) return true;
  using RowsByState =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxState, kMaxRows>;
  const RowsByState pht = s.P * h.transpose();
  RowsSquare S = h * pht;
  S.diagonal() += r_diag;
  Eigen::LLT<RowsSquare> llt(S);
  if (llt.info() != Eigen::Success) return false;
  // K = P Hᵀ S⁻¹, computed as (S⁻¹ H P)ᵀ.
  const RowsByState k = llt.solve(pht.transpose()).transpose();
  s.x += k * nu;
  StateMat a = StateMat::Identity(n, n);
  a.noalias() -= k * h;
  StateMat ap = a * s.P;
  s.P.noalias() = ap * a.transpose();
  s.P.noalias() += k * r_diag.asDiagonal() * k.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  return true;
}

bool position_update(TrackState& s, const Vec3& z, const Mat3& r) {
  const int d = s.dims, n = s.size();
  ObsMat h = ObsMat::Zero(d, n);
  for (int i = 0; i < d; ++i) h(i, i) = 1.0;
  RowsVec nu = (z.head(d) - s.x.head(d));
  const auto pht = (s.P * h.transpose()).eval();
  RowsSquare S = h * pht;
  S += r.topLeftCorner(d, d);
  Eigen::LLT<RowsSquare> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const auto k = llt.solve(pht.transpose()).transpose().eval();
  s.x += k * nu;
  StateMat a = StateMat::Identity(n, n);
  a.noalias() -= k * h;
  StateMat ap = a * s.P;
  s.P.noalias() = ap * a.transpose();
  RowsSquare rr = r.topLeftCorner(d, d);
  s.P.noalias() += k * rr * k.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  return true;
}

bool covariance_ok(const TrackState& s) {
  if (!s.P.allFinite() || !s.x.allFinite()) return false;
  Eigen::LLT<StateMat> llt(s.P);
  return llt.info() == Eigen::Success;
}

}  // namespace rtls::track
