#include "rtls/track/ukf.hpp"

#include <Eigen/Cholesky>
#include <array>

#include "rtls/models/aoa_model.hpp"
#include "rtls/track/anchor_bias.hpp"
#include "rtls/track/row_update.hpp"

namespace rtls::track {

UkfWeights ukf_weights(const UkfParams& p, int n) {
  UkfWeights w;
  w.lambda = p.alpha * p.alpha * (n + p.kappa) - n;
  w.wm0 = w.lambda / (n + w.lambda);
  w.wc0 = w.wm0 + 1.0 - p.alpha * p.alpha + p.beta;
  w.wi = 1.0 / (2.0 * (n + w.lambda));
  return w;
}

void unscented_predict(const TrackState& s, const UkfParams& params, const AnchorSet& anchors,
                       const ScalarObs* rows, int m, UnscentedPrediction& out) {
  const int n = s.size();
  const UkfWeights w = ukf_weights(params, n);
  out.rows = m;
  out.ok = false;
  Eigen::LLT<StateMat> llt(s.P);
  if (llt.info() != Eigen::Success || n + w.lambda <= 0.0) return;
  const StateMat L = llt.matrixL();
  const double scale = std::sqrt(n + w.lambda);
  // Z(row, point): at most kMaxRows × (2·kMaxState + 1) values.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxRows, 2 * kMaxState + 1> Z(
      m, 2 * n + 1);
  // The sigma points, then each row at all of them (one model dispatch and anchor lookup per row).
  const int points = 2 * n + 1;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxState, 2 * kMaxState + 1> X(
      n, points);
  X.col(0) = s.x;
  for (int i = 0; i < n; ++i) {
    X.col(1 + i) = s.x + scale * L.col(i);
    X.col(1 + n + i) = s.x - scale * L.col(i);
  }
  std::array<Vec3, 2 * kMaxState + 1> p;
  for (int c = 0; c < points; ++c) p[static_cast<size_t>(c)] = position_of(s, X.col(c));
  std::array<double, 2 * kMaxState + 1> value;
  for (int r = 0; r < m; ++r) {
    if (!predict_values(rows[r], anchors, p.data(), points, value.data())) return;
    for (int c = 0; c < points; ++c) Z(r, c) = value[static_cast<size_t>(c)];
    BiasTerms bias;
    for (int k = 0, nb = bias_terms(rows[r], s, bias); k < nb; ++k)  // linear in the state
      Z.row(r) += bias[static_cast<size_t>(k)].coefficient * X.row(bias[static_cast<size_t>(k)].state);
  }
  // Angles: express every point relative to the centre point so that the mean does not straddle ±π.
  for (int r = 0; r < m; ++r)
    if (rows[r].angle())
      for (int c = 1; c < 2 * n + 1; ++c) Z(r, c) = Z(r, 0) + models::wrap_angle(Z(r, c) - Z(r, 0));
  out.z_hat = w.wm0 * Z.col(0);
  for (int c = 1; c < 2 * n + 1; ++c) out.z_hat += w.wi * Z.col(c);
  out.nu.resize(m);
  for (int r = 0; r < m; ++r) out.nu(r) = innovation(rows[r], out.z_hat(r));
  out.s_h.setZero(m, m);
  out.pxz_t.setZero(m, n);
  for (int c = 0; c < 2 * n + 1; ++c) {
    const double wc = c == 0 ? w.wc0 : w.wi;
    const RowsVec dz = Z.col(c) - out.z_hat;
    StateVec dx = StateVec::Zero(n);
    if (c > 0) dx = (c <= n ? 1.0 : -1.0) * scale * L.col((c - 1) % n);
    out.s_h.noalias() += wc * dz * dz.transpose();
    out.pxz_t.noalias() += wc * dz * dx.transpose();
  }
  out.ok = true;
}

bool unscented_update(TrackState& s, const UnscentedPrediction& up, const RowsVec& r_diag, const bool* use) {
  const int n = s.size();
  int idx[kMaxRows];
  int m = 0;
  for (int r = 0; r < up.rows; ++r)
    if (use[r]) idx[m++] = r;
  if (m == 0) return true;
  RowsSquare S(m, m);
  ObsMat pxz_t(m, n);
  RowsVec nu(m);
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) S(i, j) = up.s_h(idx[i], idx[j]);
    S(i, i) += r_diag(idx[i]);
    pxz_t.row(i) = up.pxz_t.row(idx[i]);
    nu(i) = up.nu(idx[i]);
  }
  Eigen::LLT<RowsSquare> llt(S);
  if (llt.info() != Eigen::Success) return false;
  // K = P_xz S⁻¹ = (S⁻¹ P_xzᵀ)ᵀ.
  const ObsMat kt = llt.solve(pxz_t);
  TrackState next = s;
  next.x += kt.transpose() * nu;
  // P − K S Kᵀ = P − P_xz Kᵀ.
  next.P.noalias() -= pxz_t.transpose() * kt;
  next.P = 0.5 * (next.P + next.P.transpose()).eval();
  if (!covariance_ok(next)) return false;
  s = next;
  return true;
}

}  // namespace rtls::track
