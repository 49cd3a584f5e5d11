// True-range multilateration in closed form (positioning-algorithms.md §3): the sphere equations
//   d_i² = ‖a_i‖² − 2 a_iᵀp + ‖p‖²
// differenced so that ‖p‖² cancels, giving a linear system A p = b solved by least squares.
//
//   ls          reference-differenced (eq. 4.8–4.10); the reference is the FIRST range of the epoch:
//                 (a_i − a_1)ᵀ p = ½ (d_1² − d_i² + ‖a_i‖² − ‖a_1‖²),  i = 2..N        (OLS)
//   ls-centred  each equation minus the mean of all N equations (no single reference range):
//                 (a_i − ā)ᵀ p = ½ (‖a_i‖² − mean‖a‖² − d_i² + mean d²),  i = 1..N     (OLS)
//   wls         the reference-differenced rows weighted by the inverse covariance of b. The error of b_i
//               is ≈ d_1 e_1 − d_i e_i (+ second order ½(e_1² − e_i²)), so
//                 C_b = diag(v_2 … v_N) + v_1 11ᵀ,   v_i = d_i² σ_i² + σ_i⁴ / 2
//               (σ⁴/2 is the variance of the second-order term; it keeps C_b positive definite when a
//               measured range is ≈ 0). The weights come from the measured ranges, no re-linearisation.
//               GLS with the full C_b does not depend on which range is the reference.
//
// Coordinates are shifted to the reference anchor (ls, wls) or the anchors' mean (ls-centred) before the
// rows are formed; that is the same system as (4.8), better conditioned when anchors are far from 0.
// The rank of A is checked with a column-pivoting QR and a relative threshold: rank 3 in 3D (anchors
// not coplanar), rank 2 in 2D (anchors not collinear).
//
// 2D mode (options.fixed_height = H): x, y are solved with z = H, from horizontal ranges
//   d_h,i = sqrt(max(d_i² − (H − z_i)², 0))        (kClamped when a clamp was needed)
// Anchors may sit at different heights. When they all share one height the differencing cancels any
// common height offset exactly, so a wrong H leaves x, y unbiased (RC-4).
//
// Only the ranges of the epoch are used; TDOAs and AoAs in the same view are ignored (not in `used`,
// not in chi²/cov).
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>

#include "rtls/models/linear_system.hpp"
#include "rtls/models/range_model.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls {
namespace {

/// A pivot of the column-pivoting QR below this fraction of the largest one counts as zero.
constexpr double kRankThreshold = 1e-9;

enum class Variant { kReference, kCentred, kWeighted };

template <int D>
using RowsMatCol = Eigen::Matrix<double, Eigen::Dynamic, D, Eigen::ColMajor, kMaxRows, D>;

/// Anchor positions (first D coordinates used), effective ranges and sigmas of the ranges.
struct RangeRows {
  int n = 0;
  RowsMat<3> pos;
  RowsVec d;
  RowsVec sigma;
  bool clamped = false;
};

void collect(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o, RangeRows& rows) {
  rows.n = static_cast<int>(m.ranges.size());
  rows.pos.resize(rows.n, 3);
  rows.d.resize(rows.n);
  rows.sigma.resize(rows.n);
  for (int i = 0; i < rows.n; ++i) {
    const RangeMeas& r = m.ranges[i];
    const Vec3& a = anchors.position(r.anchor);
    rows.pos.row(i) = a.transpose();
    rows.sigma(i) = models::sigma_of(r, o.noise);
    double d = r.range;
    if (o.fixed_height) {
      const double dz = *o.fixed_height - a.z();
      const double d2 = d * d - dz * dz;
      if (d2 < 0.0) rows.clamped = true;
      d = std::sqrt(std::max(d2, 0.0));
    }
    rows.d(i) = d;
  }
}

/// Builds and solves the differenced system in D dimensions. Returns nullptr or a failure message.
template <int D>
const char* solve_rows(const RangeRows& rows, Variant variant, Eigen::Matrix<double, D, 1>& out) {
  using VecD = Eigen::Matrix<double, D, 1>;
  const int n = rows.n;
  VecD origin;
  RowsMatCol<D> a;
  RowsVec b;
  if (variant == Variant::kCentred) {
    origin = rows.pos.leftCols<D>().colwise().mean().transpose();
    a.resize(n, D);
    b.resize(n);
    double mean_c2 = 0.0;
    double mean_d2 = 0.0;
    for (int i = 0; i < n; ++i) {
      a.row(i) = rows.pos.row(i).head<D>() - origin.transpose();
      mean_c2 += a.row(i).squaredNorm() / n;
      mean_d2 += rows.d(i) * rows.d(i) / n;
    }
    for (int i = 0; i < n; ++i)
      b(i) = 0.5 * (a.row(i).squaredNorm() - mean_c2 - rows.d(i) * rows.d(i) + mean_d2);
  } else {
    origin = rows.pos.row(0).head<D>().transpose();
    a.resize(n - 1, D);
    b.resize(n - 1);
    const double d1 = rows.d(0);
    for (int i = 1; i < n; ++i) {
      a.row(i - 1) = rows.pos.row(i).head<D>() - origin.transpose();
      b(i - 1) = 0.5 * (d1 * d1 - rows.d(i) * rows.d(i) + a.row(i - 1).squaredNorm());
    }
    if (variant == Variant::kWeighted) {
      auto var = [&](int i) {
        const double s2 = rows.sigma(i) * rows.sigma(i);
        return rows.d(i) * rows.d(i) * s2 + 0.5 * s2 * s2;
      };
      RowsSquare cb;
      cb.setConstant(n - 1, n - 1, var(0));
      for (int i = 1; i < n; ++i) cb(i - 1, i - 1) += var(i);
      Eigen::LLT<RowsSquare> llt(cb);
      if (llt.info() != Eigen::Success)
        return "covariance of the differenced ranges is not positive definite";
      llt.matrixL().solveInPlace(a);
      llt.matrixL().solveInPlace(b);
    }
  }
  Eigen::ColPivHouseholderQR<RowsMatCol<D>> qr;
  qr.setThreshold(kRankThreshold);
  qr.compute(a);
  if (qr.rank() < D) {
    // The rank of the anchors' differences says what they span: a plane (the 2-D mode with a known
    // height can still fix), a line (the 2-D mode cannot either), or one point.
    if (qr.rank() == 0) return "the anchors are all at one position: no fix";
    if (D == 3 && qr.rank() == 2)
      return "anchors are coplanar: 3D multilateration is rank deficient; use the 2D mode with a known "
             "height (--dims 2 --height H), or raise one anchor out of their plane";
    return D == 3
               ? "anchors are collinear: no 3D fix and no 2D one either; add an anchor off their line"
               : "anchors are collinear: 2D multilateration is rank deficient; add an anchor off their line";
  }
  out = origin + qr.solve(b);
  return nullptr;
}

SolveResult solve_ranges(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                         Variant variant) {
  if (auto bad = check_input(anchors, m, o)) return *bad;
  if (m.ranges.empty() && m.count() > 0)
    return failed(SolveStatus::kUnsupported,
                  "multilateration takes ranges (use chan / aoa-ls / gn for other kinds)");
  const bool planar = o.fixed_height.has_value();
  const int needed = planar ? 3 : 4;
  if (static_cast<int>(m.ranges.size()) < needed)
    return failed(SolveStatus::kTooFewMeasurements, planar
                                                        ? "multilateration needs at least 3 ranges in 2D mode"
                                                        : "multilateration needs at least 4 ranges in 3D");

  RangeRows rows;
  collect(anchors, m, o, rows);
  SolveResult result;
  const char* msg = nullptr;
  if (planar) {
    Vec2 xy;
    msg = solve_rows<2>(rows, variant, xy);
    result.p = Vec3(xy.x(), xy.y(), *o.fixed_height);
  } else {
    Vec3 p;
    msg = solve_rows<3>(rows, variant, p);
    result.p = p;
  }
  if (msg) return failed(SolveStatus::kDegenerateGeometry, msg);
  if (!result.p.allFinite())
    return failed(SolveStatus::kNoSolution, "multilateration produced a non-finite position");
  if (rows.clamped) result.flags |= fix_flag::kClamped;
  result.used = rows.n >= 64 ? ~uint64_t{0} : (uint64_t{1} << rows.n) - 1;
  result.iterations = 0;
  const MeasurementView ranges_only{m.ranges, {}, {}};
  finish_result(anchors, ranges_only, o, result);
  return result;
}

}  // namespace

SolveResult solve_ls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  return solve_ranges(anchors, m, o, Variant::kReference);
}

SolveResult solve_ls_centred(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  return solve_ranges(anchors, m, o, Variant::kCentred);
}

SolveResult solve_wls(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  return solve_ranges(anchors, m, o, Variant::kWeighted);
}

}  // namespace rtls
