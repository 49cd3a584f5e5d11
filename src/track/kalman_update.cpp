#include "rtls/track/kalman_update.hpp"

#include <Eigen/Cholesky>

namespace rtls::track {
namespace {

// Joseph form P⁺ = (I − K H) P (I − K H)ᵀ + K R Kᵀ, with I − K H applied as the identity plus a
// rank-m correction: A P = P − K (P Hᵀ)ᵀ (P symmetric), then (A P) Aᵀ = A P − (A P Hᵀ) Kᵀ. The
// identities hold for any gain, so this keeps what the Joseph form is for (valid for a gain that is
// not the optimal one, no P − K H P cancellation), at O(n² m) instead of the O(n³) of forming A.
template <class K, class H, class Pht, class R>
void joseph_update(StateMat& p, const K& k, const H& h, const Pht& pht, const R& r) {
  StateMat ap = p;
  ap.noalias() -= k * pht.transpose();
  const auto aph = (ap * h.transpose()).eval();
  p = ap;
  p.noalias() -= aph * k.transpose();
  p.noalias() += k * r * k.transpose();
  p = 0.5 * (p + p.transpose()).eval();
}

}  // namespace

double innovation_variance(const TrackState& s, const StateRow& h, double r) {
  return (h * s.P * h.transpose())(0, 0) + r;
}

void scalar_update(TrackState& s, const StateRow& h, double nu, double r) {
  const StateVec ph = s.P * h.transpose();
  const double S = h.dot(ph) + r;
  const StateVec k = ph / S;
  s.x += k * nu;
  joseph_update(s.P, k, h, ph, Eigen::Matrix<double, 1, 1>::Constant(r));
}

bool batch_update(TrackState& s, const ObsMat& h, const RowsVec& nu, const RowsVec& r_diag) {
  const int m = static_cast<int>(h.rows());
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
  joseph_update(s.P, k, h, pht, r_diag.asDiagonal());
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
  const RowsSquare rr = r.topLeftCorner(d, d);
  joseph_update(s.P, k, h, pht, rr);
  return true;
}

bool covariance_ok(const TrackState& s) {
  if (!s.P.allFinite() || !s.x.allFinite()) return false;
  Eigen::LLT<StateMat> llt(s.P);
  return llt.info() == Eigen::Success;
}

}  // namespace rtls::track
