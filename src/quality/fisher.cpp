#include "rtls/quality/fisher.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "rtls/models/linear_system.hpp"

namespace rtls::quality {
namespace {

/// Eigenvalues of Q below this fraction of the largest are taken as exact zeros of Q = D·Σ·Dᵀ.
constexpr double kNoiseRankTolerance = 1e-10;

bool positive_finite_diagonal(const RowsSquare& q) {
  for (int i = 0; i < q.rows(); ++i)
    if (!(q(i, i) > 0.0) || !std::isfinite(q(i, i))) return false;
  return true;
}

/// Rows [lo, lo + n) hold every non-zero off-diagonal element of Q (n = 0: Q is diagonal). With
/// models::noise_covariance this is the TDOA block; every other row is independent.
struct CorrelatedBlock {
  int lo = 0;
  int n = 0;
};

CorrelatedBlock correlated_block(const RowsSquare& q) {
  const int rows = static_cast<int>(q.rows());
  int lo = rows, hi = -1;
  for (int c = 0; c < rows; ++c)
    for (int r = 0; r < rows; ++r)
      if (r != c && q(r, c) != 0.0) {
        lo = std::min({lo, r, c});
        hi = std::max({hi, r, c});
      }
  return hi < 0 ? CorrelatedBlock{} : CorrelatedBlock{lo, hi - lo + 1};
}

// A correlated block is handled in correlation form: with S = sqrt(diag Q), R = S⁻¹QS⁻¹ (unit diagonal,
// dimensionless whatever the mix of m² and rad²) and J̃ = S⁻¹J, F = J̃ᵀ R⁻¹ J̃. When R is singular
// (redundant correlated TDOAs) F = J̃ᵀ R⁺ J̃; this equals Jᵀ Q⁺ J because J = Q·W for some W (every TDOA
// row is a combination of the rows of D, whose range Q = D·Σ·Dᵀ spans), so both are WᵀQW.
//
// Square / Rows are fixed-capacity types of kMaxMeasurements rows: only TDOAs are correlated, and an
// epoch has at most kMaxMeasurements of them, so the Cholesky and eigen-solver workspace (on the stack)
// is a quarter of what kMaxRows-sized matrices would need.

/// F = J̃ᵀ R⁺ J̃ for a positive semi-definite R of deficient rank. Kept out of line: the eigen-solver's
/// workspace is only on the stack when it is needed.
template <typename Square, typename Rows>
[[gnu::noinline]] Mat3 information_pseudo_inverse(const Square& r, const Rows& j) {
  Eigen::SelfAdjointEigenSolver<Square> eig(r);
  const auto& ev = eig.eigenvalues();
  const double limit = kNoiseRankTolerance * ev(ev.size() - 1);
  Rows x = eig.eigenvectors().transpose() * j;
  for (int k = 0; k < x.rows(); ++k) x.row(k) *= ev(k) > limit ? 1.0 / std::sqrt(ev(k)) : 0.0;
  return x.transpose() * x;
}

/// Information of the correlated rows. Cholesky R = L·Lᵀ, X = L⁻¹J̃, F = XᵀX; when R is numerically
/// singular the pseudo-inverse. Cholesky without pivoting succeeds on a rank-deficient R whenever
/// rounding leaves a last pivot slightly positive, so the pivots (≤ 1 for a unit diagonal) are checked
/// too, not only the factorisation status.
template <typename Square, typename Rows, typename QBlock, typename JBlock>
[[gnu::noinline]] Mat3 block_information(const QBlock& q, const JBlock& jacobian, bool& redundant) {
  const auto inv_sd = q.diagonal().cwiseSqrt().cwiseInverse().eval();
  const Square r = inv_sd.asDiagonal() * q * inv_sd.asDiagonal();
  Rows j = inv_sd.asDiagonal() * jacobian;
  const Eigen::LLT<Square> llt(r);
  if (llt.info() == Eigen::Success &&
      llt.matrixLLT().diagonal().array().square().minCoeff() > kNoiseRankTolerance) {
    llt.matrixL().solveInPlace(j);
    return j.transpose() * j;
  }
  redundant = true;
  return information_pseudo_inverse(r, j);
}

using BlockSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxMeasurements,
                                  kMaxMeasurements>;
using BlockRows = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor, kMaxMeasurements, 3>;

}  // namespace

const char* crlb_status_name(CrlbStatus s) {
  switch (s) {
    case CrlbStatus::kOk:
      return "ok";
    case CrlbStatus::kDegenerate:
      return "degenerate_geometry";
    case CrlbStatus::kInvalidInput:
      return "invalid_input";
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
  // Independent rows: Σ J_kᵀJ_k / q_kk; the correlated block (if any) through its own inverse.
  const CorrelatedBlock block = correlated_block(q);
  Mat3 f = Mat3::Zero();
  for (int k = 0; k < sys.rows; ++k)
    if (k < block.lo || k >= block.lo + block.n)
      f += sys.jacobian.row(k).transpose() * sys.jacobian.row(k) / q(k, k);
  if (block.n > 0) {
    if (block.n > kMaxMeasurements) {  // not produced by models::noise_covariance today
      out.message = "correlated noise block larger than kMaxMeasurements rows";
      return out;
    }
    f += block_information<BlockSquare, BlockRows>(q.block(block.lo, block.lo, block.n, block.n),
                                                   sys.jacobian.middleRows(block.lo, block.n),
                                                   out.redundant_tdoa);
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
