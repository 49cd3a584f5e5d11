// Closed-form TDOA fix (tdoa-wls-crlb-autopositioning.md §3.4, TC-5/TC-7), and the common-reference
// preparation shared with chan (chan_tdoa.cpp). See tdoa_closed_form.hpp for the equations.
//
// Minimal case: M = 4 anchors in 3D, M = 3 in 2D. With more, p0 and p1 are the Q-weighted least-squares
// solutions of the linear rows (all differences are used; documented choice instead of "first four").
//
// Roots: r_1 must be > 0 and every r_i = r_1 + d_{i,1} ≥ 0, each to a tolerance of 3σ of the difference
// (a tag next to an anchor has r ≈ 0 and noise may make it slightly negative). No admissible root →
// kNoSolution. Two admissible roots → kAmbiguous with result.alternative; the root nearer options.prior
// if given, else the root nearer the centroid of the anchors used (tags are usually inside or near the
// anchors' hull; the spurious root of the hyperboloid pair tends to lie far outside).
// A negative discriminant (noise near the tangent case) is clamped to 0 with kClamped.
#include "rtls/solve/tdoa_closed_form.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>

#include "rtls/models/linear_system.hpp"
#include "rtls/solve/geometry.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::tdoa {
namespace {

constexpr double kRankThreshold = 1e-9;  ///< relative pivot threshold of the QR rank check
constexpr double kAdmissibleSigmas = 3.0;

template <int D>
using RowsMatCol = Eigen::Matrix<double, Eigen::Dynamic, D, Eigen::ColMajor, kMaxRows, D>;

template <int D>
ClosedForm roots_in(const ReferencedTdoas& sys) {
  using VecD = Eigen::Matrix<double, D, 1>;
  ClosedForm out;
  const int n = sys.n;
  RowsMatCol<D> g = sys.rel.leftCols<D>();
  RowsVec h = sys.h;
  RowsVec dd = sys.d;
  Eigen::LLT<RowsSquare> llt(sys.q);
  if (llt.info() != Eigen::Success) {
    out.status = SolveStatus::kInvalidInput;
    out.message = "TDOA noise covariance is not positive definite";
    return out;
  }
  llt.matrixL().solveInPlace(g);
  llt.matrixL().solveInPlace(h);
  llt.matrixL().solveInPlace(dd);
  Eigen::ColPivHouseholderQR<RowsMatCol<D>> qr;
  qr.setThreshold(kRankThreshold);
  qr.compute(g);
  if (qr.rank() < D) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.message = qr.rank() == 0 ? "TDOA anchors are all at one position: no fix"
                  : D == 3 && qr.rank() == 2
                      ? "TDOA anchors are coplanar: no 3D fix (use the 2D mode with a known height)"
                  : D == 3 ? "TDOA anchors are collinear: no 3D fix and no 2D one either; add an "
                             "anchor off their line"
                           : "TDOA anchors are collinear: no 2D fix";
    return out;
  }
  const VecD p0 = qr.solve(h);
  const VecD p1 = qr.solve(dd);
  const double extra = D == 2 ? sys.height * sys.height : 0.0;
  const double a = p1.squaredNorm() - 1.0;
  const double b = -2.0 * p1.dot(p0);
  const double c = p0.squaredNorm() + extra;

  std::array<double, 2> r{kNaN, kNaN};
  if (std::abs(a) <= 1e-12 * std::max(1.0, p1.squaredNorm())) {
    if (b == 0.0) {
      out.status = SolveStatus::kNoSolution;
      out.message = "TDOA closed form has no root (degenerate quadratic)";
      return out;
    }
    r[0] = -c / b;
    out.roots = 1;
  } else {
    double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) {
      out.clamped = true;
      disc = 0.0;
    }
    if (disc == 0.0) {
      r[0] = -b / (2.0 * a);
      out.roots = 1;
    } else {
      const double qq = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      r[0] = qq / a;
      r[1] = c / qq;
      out.roots = 2;
    }
  }
  double min_var = sys.q(0, 0);
  for (int i = 1; i < n; ++i) min_var = std::min(min_var, sys.q(i, i));
  for (int k = 0; k < out.roots; ++k) {
    ClosedFormRoot& root = out.root[static_cast<size_t>(k)];
    root.r1 = r[static_cast<size_t>(k)];
    const VecD rel = p0 - p1 * root.r1;
    Vec3 p = sys.origin;
    p.head<D>() += rel;
    if (D == 2) p.z() += sys.height;
    root.p = p;
    bool ok = root.p.allFinite() && root.r1 > -kAdmissibleSigmas * std::sqrt(min_var);
    for (int i = 0; i < n && ok; ++i)
      if (root.r1 + sys.d(i) < -kAdmissibleSigmas * std::sqrt(sys.q(i, i))) ok = false;
    root.admissible = ok;
  }
  return out;
}

}  // namespace

void reference_tdoas(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                     int min_differences, ReferencedTdoas& out) {
  auto set_fail = [&](SolveStatus s, const char* msg) {
    out.status = s;
    out.message = msg;
  };
  out.status = SolveStatus::kOk;
  out.message = "";
  if (auto bad = check_input(anchors, m, o)) return set_fail(bad->status, bad->message);
  if (m.tdoas.empty() && m.count() > 0)
    return set_fail(SolveStatus::kUnsupported,
                    "chan / tdoa-closed take TDOAs (use ls / aoa-ls / gn for other kinds)");
  const int n = static_cast<int>(m.tdoas.size());
  if (n < min_differences)
    return set_fail(
        SolveStatus::kTooFewMeasurements,
        "too few TDOAs: the closed forms need differences to 3 anchors besides the reference in 3D "
        "(2 in 2D mode), chan one more");
  const int ref = m.tdoas[0].anchor_a;
  for (int i = 0; i < n; ++i) {
    if (m.tdoas[i].anchor_a != ref)
      return set_fail(
          SolveStatus::kUnsupported,
          "chan needs TDOAs against one reference anchor (the same anchor_a for all differences)");
    for (int j = 0; j < i; ++j)
      if (m.tdoas[j].anchor_b == m.tdoas[i].anchor_b)
        return set_fail(SolveStatus::kInvalidInput, "the same TDOA pair appears twice in one epoch");
  }
  out.reference = ref;
  out.origin = anchors.position(ref);
  out.n = n;
  out.dims = o.fixed_height ? 2 : 3;
  out.height = o.fixed_height ? *o.fixed_height - out.origin.z() : 0.0;
  out.rel.resize(n, 3);
  out.d.resize(n);
  out.h.resize(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 rel = anchors.position(m.tdoas[i].anchor_b) - out.origin;
    const double d = m.tdoas[i].ddiff;
    out.rel.row(i) = rel.transpose();
    out.d(i) = d;
    out.h(i) = 0.5 * (rel.squaredNorm() - d * d);
    if (out.dims == 2) out.h(i) -= rel.z() * out.height;
  }
  models::noise_covariance(tdoas_only(m), o.noise, out.q);
}

ClosedForm closed_form_roots(const ReferencedTdoas& sys) {
  if (sys.n < sys.dims) {
    ClosedForm out;
    out.status = SolveStatus::kTooFewMeasurements;
    out.message = "TDOA closed form needs as many differences as unknown coordinates";
    return out;
  }
  return sys.dims == 2 ? roots_in<2>(sys) : roots_in<3>(sys);
}

SolveResult solve_closed_form(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
                              const ReferencedTdoas& sys) {
  const ClosedForm cf = closed_form_roots(sys);
  if (cf.status != SolveStatus::kOk) return failed(cf.status, cf.message);
  int admissible[2] = {-1, -1};
  int count = 0;
  for (int k = 0; k < cf.roots; ++k)
    if (cf.root[static_cast<size_t>(k)].admissible) admissible[count++] = k;
  if (count == 0)
    return failed(
        SolveStatus::kNoSolution,
        "TDOA closed form: no admissible root (negative range); the differences do not fit the anchors");
  SolveResult result;
  int pick = admissible[0];
  if (count == 2) {
    const Vec3& pa = cf.root[0].p;
    const Vec3& pb = cf.root[1].p;
    Vec3 target = sys.origin;
    if (o.prior) {
      target = *o.prior;
    } else {
      for (int i = 0; i < sys.n; ++i) target += anchors.position(m.tdoas[i].anchor_b);
      target /= sys.n + 1;
    }
    pick = (pa - target).squaredNorm() <= (pb - target).squaredNorm() ? 0 : 1;
    result.alternative = cf.root[static_cast<size_t>(1 - pick)].p;
    result.flags |= fix_flag::kAmbiguous;
  }
  result.p = cf.root[static_cast<size_t>(pick)].p;
  if (cf.clamped) result.flags |= fix_flag::kClamped;
  const int offset = static_cast<int>(m.ranges.size());
  result.used = ((sys.n >= 64 ? ~uint64_t{0} : (uint64_t{1} << sys.n) - 1)) << offset;
  result.iterations = 0;
  finish_result(anchors, tdoas_only(m), o, result);
  return result;
}

}  // namespace rtls::tdoa

namespace rtls {

SolveResult solve_tdoa_closed(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  tdoa::ReferencedTdoas sys;
  tdoa::reference_tdoas(anchors, m, o, o.fixed_height ? 2 : 3, sys);
  if (sys.status != SolveStatus::kOk) {
    SolveResult r;
    r.status = sys.status;
    r.message = sys.message;
    return r;
  }
  return tdoa::solve_closed_form(anchors, m, o, sys);
}

}  // namespace rtls
