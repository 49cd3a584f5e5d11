#include "rtls/track/update_strategies.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "rtls/solve/solvers.hpp"
#include "rtls/track/kalman_update.hpp"
#include "rtls/track/row_update.hpp"

namespace rtls::track {
namespace {

// Scalar-equivalent normalised innovation of a d-dimensional NIS: the ±e σ scalar gate with the
// same tail probability, so that one gate threshold serves rows and position fixes.
double equivalent_e(double nis, int dof) {
  if (dof == 1) return std::sqrt(std::max(nis, 0.0));
  const double p = chi2_cdf(dof, nis);
  if (p >= 1.0 - 1e-15) return 8.0;  // beyond double resolution of the tail: far outside any gate
  return std::sqrt(chi2_quantile(1, p));
}

void count_used(UpdateStats& st, const ScalarObs& o, double nu) {
  st.residual_sq += nu * nu;
  st.used |= uint64_t{1} << o.meas;
}

}  // namespace

void update_ekf_sequential(TrackState& s, const ObsList& rows, const AnchorSet& anchors, double dt,
                           const RowJudge& judge, UpdateStats& st) {
  const double dt_row = rows.n > 0 ? dt / rows.n : 0.0;
  for (int i = 0; i < rows.n; ++i) {
    const ScalarObs& o = rows.rows[static_cast<size_t>(i)];
    const RowLinearisation row = linearise_row(o, anchors, s, s.x);
    if (!row.valid) continue;
    double w = 1.0;
    if (!judge(row.nu / std::sqrt(innovation_variance(s, row.h, row.r)), dt_row, w, st)) continue;
    scalar_update(s, row.h, row.nu, row.r / w);
    ++st.accepted;
    count_used(st, o, row.nu);
  }
  st.iterations = 1;
}

void update_ekf_batch(TrackState& s, const ObsList& rows, const AnchorSet& anchors, int iterations, double dt,
                      const RowJudge& judge, UpdateStats& st) {
  const int n = s.size(), m = rows.n;
  const double dt_row = m > 0 ? dt / m : 0.0;
  const TrackState prior = s;
  bool use[kMaxRows];
  RowsVec r_eff(m);
  int used_rows = 0;
  // Gate and weights from the innovations at the prior.
  for (int i = 0; i < m; ++i) {
    const ScalarObs& o = rows.rows[static_cast<size_t>(i)];
    const RowLinearisation row = linearise_row(o, anchors, prior, prior.x);
    double w = 1.0;
    use[i] = row.valid && judge(row.nu / std::sqrt(innovation_variance(prior, row.h, row.r)), dt_row, w, st);
    if (!use[i]) continue;
    r_eff(i) = row.r / w;
    ++used_rows;
    count_used(st, o, row.nu);
  }
  if (used_rows == 0) return;
  // Iterated EKF: x_{j+1} = x⁻ + K_j (z − h(x_j) − H_j (x⁻ − x_j)), P from the last linearisation.
  StateVec xj = prior.x;
  for (int it = 0; it < std::max(1, iterations); ++it) {
    ObsMat h = ObsMat::Zero(used_rows, n);
    RowsVec nu(used_rows), rr(used_rows);
    int k = 0;
    for (int i = 0; i < m; ++i) {
      if (!use[i]) continue;
      const RowLinearisation row = linearise_row(rows.rows[static_cast<size_t>(i)], anchors, prior, xj);
      if (row.valid) {  // undefined at this iterate (on an anchor): the row carries nothing this time
        h.row(k) = row.h;
        nu(k) = row.nu - (row.h * (prior.x - xj))(0, 0);
      } else {
        nu(k) = 0.0;
      }
      rr(k) = r_eff(i);
      ++k;
    }
    TrackState next = prior;
    if (!batch_update(next, h, nu, rr)) return;
    const double step = (next.x - xj).head(s.dims).norm();
    xj = next.x;
    s = next;
    st.iterations = it + 1;
    if (step < 1e-4) break;
  }
  st.accepted = used_rows;
}

void update_ukf(TrackState& s, const ObsList& rows, const AnchorSet& anchors, const UkfParams& params,
                double dt, const RowJudge& judge, UpdateStats& st) {
  const int m = rows.n;
  const double dt_row = m > 0 ? dt / m : 0.0;
  UnscentedPrediction up;
  unscented_predict(s, params, anchors, rows.rows.data(), m, up);
  if (!up.ok) return;
  bool use[kMaxRows];
  RowsVec r_eff(m);
  int used_rows = 0;
  for (int i = 0; i < m; ++i) {
    const ScalarObs& o = rows.rows[static_cast<size_t>(i)];
    const double r = o.sigma * o.sigma;
    double w = 1.0;
    use[i] = judge(up.nu(i) / std::sqrt(up.s_h(i, i) + r), dt_row, w, st);
    if (!use[i]) continue;
    r_eff(i) = r / w;
    ++used_rows;
    count_used(st, o, up.nu(i));
  }
  if (used_rows == 0 || !unscented_update(s, up, r_eff, use)) {
    st.accepted = 0;
    st.used = 0;
    return;
  }
  st.accepted = used_rows;
  st.iterations = 1;
}

void update_kf(TrackState& s, const Epoch& epoch, const AnchorSet& anchors, Method pre_method,
               const SolveOptions& solve_options, double dt, const RowJudge& judge, UpdateStats& st) {
  const SolveResult r = solve(pre_method, anchors, epoch.view(), solve_options);
  const int d = s.dims;
  if (!r.ok() || !r.p.allFinite() || !r.cov.allFinite()) return;
  Mat3 R = r.cov;
  for (int i = 0; i < d; ++i) R(i, i) = std::max(R(i, i), 1e-8);
  Vec3 nu = Vec3::Zero();
  nu.head(d) = r.p.head(d) - s.x.head(d);
  Mat3 S = Mat3::Identity();
  S.topLeftCorner(d, d) = s.P.topLeftCorner(d, d) + R.topLeftCorner(d, d);
  const double nis = nu.dot(S.ldlt().solve(nu));
  double w = 1.0;
  if (!judge(equivalent_e(nis, d), dt, w, st)) return;
  if (!position_update(s, r.p, R / w)) return;
  st.accepted = 1;
  st.residual_sq = nu.squaredNorm();
  st.used = r.used;
  st.iterations = r.iterations;
}

}  // namespace rtls::track
