#include "rtls/quality/fisher.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "rtls/models/linear_system.hpp"

namespace rtls::quality {
namespace {

/// Eigenvalues of Q below this fraction of the largest are taken as exact zeros of Q = D·Σ·Dᵀ.
constexpr double kNoiseRankTolerance = 1e-10;

bool is_diagonal(const RowsSquare& q) {
  for (int c = 0; c < q.cols(); ++c)
    for (int r = 0; r < q.rows(); ++r)
      if (r != c && q(r, c) != 0.0) return false;
  return true;
}

bool positive_finite_diagonal(const RowsSquare& q) {
  for (int i = 0; i < q.rows(); ++i)
    if (!(q(i, i) > 0.0) || !std::isfinite(q(i, i))) return false;
  return true;
}

// Correlated rows are handled in correlation form: with S = sqrt(diag Q), R = S⁻¹QS⁻¹ (unit diagonal,
// dimensionless whatever the mix of m² and rad²) and J̃ = S⁻¹J, F = J̃ᵀ R⁻¹ J̃. When R is singular (redundant
// correlated TDOAs) F = J̃ᵀ R⁺ J̃; this equals Jᵀ Q⁺ J because J = Q·W for some W (every TDOA row is a
// combination of the rows of D, whose range Q = D·Σ·Dᵀ spans), so both are WᵀQW.

/// F = J̃ᵀ R⁺ J̃ for a positive semi-definite R of deficient rank. Kept out of line: the eigen-solver's
/// workspace is only on the stack when it is needed.
[[gnu::noinline]] Mat3 information_pseudo_inverse(const RowsSquare& r, const RowsMat<3>& j) {
  Eigen::SelfAdjointEigenSolver<RowsSquare> eig(r);
  const auto& ev = eig.eigenvalues();
  const double limit = kNoiseRankTolerance * ev(ev.size() - 1);
  RowsMat<3> x = eig.eigenvectors().transpose() * j;
  for (int k = 0; k < x.rows(); ++k) x.row(k) *= ev(k) > limit ? 1.0 / std::sqrt(ev(k)) : 0.0;
  return x.transpose() * x;
}

/// F = J̃ᵀ R⁻¹ J̃ through R = L·Lᵀ, X = L⁻¹J̃, F = XᵀX. False if R is numerically singular: Cholesky
/// without pivoting succeeds on a rank-deficient R whenever rounding leaves a last pivot slightly
/// positive, so the pivots (≤ 1 for a unit diagonal) are checked too, not only the factorisation status.
bool information_cholesky(const RowsSquare& r, RowsMat<3> j, Mat3& f) {
  Eigen::LLT<RowsSquare> llt(r);
  if (llt.info() != Eigen::Success) return false;
  if (!(llt.matrixLLT().diagonal().array().square().minCoeff() > kNoiseRankTolerance)) return false;
  llt.matrixL().solveInPlace(j);
  f = j.transpose() * j;
  return true;
}

}  // namespace

const char* crlb_status_name(CrlbStatus s) {
  switch (s) {
    case CrlbStatus::kOk: return "ok";
    case CrlbStatus::kDegenerate: return "degenerate_geometry";
    case CrlbStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

Fisher fisher_information(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p,
                          const NoiseModel& noise, int dims) {
  Fisher out;
  if (const char* error = models::validate(anchors, m)) {
    out.message = error;
    return out;
  }
  if ((dims != 2 && dims != 3) || !p.allFinite()) {
    out.message = dims != 2 && dims != 3 ? "dims must be 2 or 3" : "point is not finite";
    return out;
  }
  models::LinearSystem sys;
  models::linearize(anchors, m, p, sys);
  RowsSquare q;
  models::noise_covariance(m, noise, q);
  if (!positive_finite_diagonal(q)) {
    out.message = "a measurement has zero or non-finite variance (sigma and NoiseModel default both 0?)";
    return out;
  }
  Mat3 f;
  if (is_diagonal(q)) {
    const RowsVec inv_var = q.diagonal().cwiseInverse();
    f = sys.jacobian.transpose() * inv_var.asDiagonal() * sys.jacobian;
  } else {
    const RowsVec inv_sd = q.diagonal().cwiseSqrt().cwiseInverse();
    q = inv_sd.asDiagonal() * q * inv_sd.asDiagonal();
    sys.jacobian = inv_sd.asDiagonal() * sys.jacobian;
    if (!information_cholesky(q, sys.jacobian, f)) {
      f = information_pseudo_inverse(q, sys.jacobian);
      out.redundant_tdoa = true;
    }
  }
  if (dims == 2) {
    f.row(2).setZero();
    f.col(2).setZero();
  }
  out.information = 0.5 * (f + f.transpose());  // exact symmetry for the eigen-analysis
  out.rows = sys.rows - sys.invalid_rows;
  out.status = CrlbStatus::kOk;
  return out;
}

}  // namespace rtls::quality
