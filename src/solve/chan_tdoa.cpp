// Chan-style two-step WLS for TDOAs against one reference anchor (tdoa-wls-crlb-autopositioning.md
// §3.2–3.4, TC-2/TC-4/TC-6/TC-8), with the paper's errata corrected (see chan_tdoa.hpp for the steps).
//
// Needs M ≥ 5 anchors in 3D (M ≥ 4 in 2D) for step 1. With exactly one anchor fewer, or when step 1 is
// rank deficient although the positions are not (e.g. a far-away tag, where d_{i,1} becomes an affine
// function of the anchor positions), it falls back to the quadratic closed form (tdoa_closed_form.cpp)
// and flags kFallback. Q is the epoch's TDOA noise covariance from models::noise_covariance: for the
// default correlated model and a common reference that is σ_arr²(I + 11ᵀ) scaled from the sigmas.
// result.iterations = 3 (two step-1 solves, one step-2 solve).
#include "rtls/solve/chan_tdoa.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>

#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::tdoa {
namespace {

constexpr double kRankThreshold = 1e-9;  ///< relative pivot threshold of the QR rank check
constexpr double kMinRange = 1e-3;       ///< m; floor of the B = diag(r_i) weights (tag on an anchor)
constexpr double kSignSigmas = 3.0;      ///< step-2 sign guard, in σ of the step-1 coordinate

template <int Cols>
using RowsMatCol = Eigen::Matrix<double, Eigen::Dynamic, Cols, Eigen::ColMajor, kMaxRows, Cols>;

/// Index of unknown k (positions 0..D−1, then r_1) in the 4-vector layout (x, y, z, r_1).
constexpr int slot(int k, int dims) { return k < dims ? k : 3; }

template <int D>
struct Step1 {
  static constexpr int K = D + 1;
  using VecK = Eigen::Matrix<double, K, 1>;
  using MatK = Eigen::Matrix<double, K, K>;

  /// One WLS solve with weighting Ψ. Returns nullptr or a failure message; rank is always set.
  static const char* pass(const ReferencedTdoas& sys, const RowsSquare& psi, VecK& theta, MatK& cov,
                          int& rank) {
    const int n = sys.n;
    RowsMatCol<K> g(n, K);
    g.leftCols(D) = sys.rel.leftCols(D);
    g.col(D) = sys.d;
    RowsVec h = sys.h;
    Eigen::LLT<RowsSquare> llt(psi);
    if (llt.info() != Eigen::Success) {
      rank = 0;
      return "TDOA weighting matrix is not positive definite";
    }
    llt.matrixL().solveInPlace(g);
    llt.matrixL().solveInPlace(h);
    Eigen::ColPivHouseholderQR<RowsMatCol<K>> qr;
    qr.setThreshold(kRankThreshold);
    qr.compute(g);
    rank = static_cast<int>(qr.rank());
    if (rank < K) {
      return n < K ? "chan step 1 needs M >= 5 anchors in 3D (M >= 4 in 2D)"
                   : "chan step 1 is rank deficient (anchors coplanar, or tag far away)";
    }
    theta = qr.solve(h);
    const MatK r = qr.matrixR().topLeftCorner(K, K).template triangularView<Eigen::Upper>();
    const MatK rinv = r.template triangularView<Eigen::Upper>().solve(MatK::Identity());
    const MatK cov_perm = rinv * rinv.transpose();
    cov = qr.colsPermutation() * cov_perm * qr.colsPermutation().transpose();
    return nullptr;
  }

  static ChanStep1 run(const ReferencedTdoas& sys, int passes) {
    ChanStep1 out;
    VecK theta;
    MatK cov;
    if (const char* msg = pass(sys, sys.q, theta, cov, out.rank)) {
      out.status = out.rank == 0 ? SolveStatus::kInvalidInput : SolveStatus::kDegenerateGeometry;
      out.message = msg;
      return out;
    }
    for (int it = 1; it < passes; ++it) {
      Vec3 p_rel = Vec3::Zero();
      p_rel.head<D>() = theta.template head<D>();
      if (D == 2) p_rel.z() = sys.height;
      RowsVec b(sys.n);
      for (int i = 0; i < sys.n; ++i) b(i) = std::max((p_rel - sys.rel.row(i).transpose()).norm(), kMinRange);
      RowsSquare psi = b.asDiagonal() * sys.q * b.asDiagonal();
      if (const char* msg = pass(sys, psi, theta, cov, out.rank)) {
        out.status = out.rank == 0 ? SolveStatus::kInvalidInput : SolveStatus::kDegenerateGeometry;
        out.message = msg;
        return out;
      }
    }
    out.theta.setZero();
    out.cov.setZero();
    for (int k = 0; k < K; ++k) {
      out.theta(slot(k, D)) = theta(k) + (k < D ? sys.origin(k) : 0.0);
      for (int l = 0; l < K; ++l) out.cov(slot(k, D), slot(l, D)) = cov(k, l);
    }
    if (D == 2) out.theta(2) = sys.origin.z() + sys.height;
    return out;
  }

  static ChanStep2 second(const ReferencedTdoas& sys, const ChanStep1& s1) {
    ChanStep2 out;
    out.p = s1.theta.head<3>();
    VecK t;
    MatK c;
    for (int k = 0; k < K; ++k) {
      t(k) = s1.theta(slot(k, D)) - (k < D ? sys.origin(k) : 0.0);
      for (int l = 0; l < K; ++l) c(k, l) = s1.cov(slot(k, D), slot(l, D));
    }
    VecK hp;
    for (int k = 0; k < D; ++k) hp(k) = t(k) * t(k);
    hp(D) = t(D) * t(D) - (D == 2 ? sys.height * sys.height : 0.0);
    Eigen::Matrix<double, K, D> gp = Eigen::Matrix<double, K, D>::Zero();
    gp.template topRows<D>().setIdentity();
    gp.row(D).setOnes();
    const MatK psi = 4.0 * (t.asDiagonal() * c * t.asDiagonal()) + 2.0 * c.cwiseProduct(c);
    Eigen::LLT<MatK> llt(psi);
    if (llt.info() != Eigen::Success || !psi.allFinite()) return out;
    llt.matrixL().solveInPlace(gp);
    llt.matrixL().solveInPlace(hp);
    const Eigen::Matrix<double, D, 1> sq = gp.colPivHouseholderQr().solve(hp);
    for (int k = 0; k < D; ++k) {
      if (std::abs(t(k)) < kSignSigmas * std::sqrt(std::max(c(k, k), 0.0))) continue;  // keep step 1
      if (sq(k) < 0.0) out.clamped = true;
      out.p(k) = sys.origin(k) + std::copysign(std::sqrt(std::max(sq(k), 0.0)), t(k));
    }
    out.ok = out.p.allFinite();
    return out;
  }
};

}  // namespace

ChanStep1 chan_step1(const ReferencedTdoas& sys, int passes) {
  return sys.dims == 2 ? Step1<2>::run(sys, passes) : Step1<3>::run(sys, passes);
}

ChanStep2 chan_step2(const ReferencedTdoas& sys, const ChanStep1& step1) {
  return sys.dims == 2 ? Step1<2>::second(sys, step1) : Step1<3>::second(sys, step1);
}

}  // namespace rtls::tdoa

namespace rtls {

SolveResult solve_chan(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  const int dims = o.fixed_height ? 2 : 3;
  tdoa::ReferencedTdoas sys;
  tdoa::reference_tdoas(anchors, m, o, dims, sys);
  SolveResult result;
  if (sys.status != SolveStatus::kOk) {
    result.status = sys.status;
    result.message = sys.message;
    return result;
  }
  auto fallback = [&] {
    SolveResult r = tdoa::solve_closed_form(anchors, m, o, sys);
    r.flags |= fix_flag::kFallback;
    return r;
  };
  if (sys.n < dims + 1) return fallback();
  const tdoa::ChanStep1 s1 = tdoa::chan_step1(sys, 2);
  if (s1.status == SolveStatus::kDegenerateGeometry) return fallback();
  if (s1.status != SolveStatus::kOk) {
    result.status = s1.status;
    result.message = s1.message;
    return result;
  }
  const tdoa::ChanStep2 s2 = tdoa::chan_step2(sys, s1);
  result.p = s2.p;
  if (!result.p.allFinite()) {
    result.status = SolveStatus::kNoSolution;
    result.message = "chan produced a non-finite position";
    return result;
  }
  if (s2.clamped) result.flags |= fix_flag::kClamped;
  const int offset = static_cast<int>(m.ranges.size());
  result.used = ((uint64_t{1} << sys.n) - 1) << offset;
  result.iterations = s2.ok ? 3 : 2;
  finish_result(anchors, tdoa::tdoas_only(m), o, result);
  return result;
}

}  // namespace rtls
