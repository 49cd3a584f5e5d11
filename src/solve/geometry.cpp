#include "rtls/solve/geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "rtls/models/kinds.hpp"
#include "rtls/models/linear_system.hpp"

namespace rtls {
namespace {
constexpr double kMaxDistanceFactor = 3.0;
}  // namespace

std::optional<SolveResult> check_input(const AnchorSet& anchors, const MeasurementView& m,
                                       const SolveOptions& o) {
  if (m.count() > kMaxMeasurements)
    return failed(SolveStatus::kTooManyMeasurements, "more measurements in one epoch than kMaxMeasurements");
  if (const char* msg = models::validate(anchors, m)) return failed(SolveStatus::kInvalidInput, msg);
  if (o.fixed_height && !std::isfinite(*o.fixed_height))
    return failed(SolveStatus::kInvalidInput, "fixed height is not finite");
  return std::nullopt;
}

GeometryCheck check_information(const Mat3& information, int dims, double max_condition) {
  GeometryCheck out;
  out.cov.setZero();
  if (!information.allFinite()) {
    out.status = SolveStatus::kDegenerateGeometry;
    out.cov = nan_mat3();
    return out;
  }
  auto analyse = [&](const auto& f, auto& cov_block) {
    using M = std::decay_t<decltype(f)>;
    // The closed-form 3×3 / 2×2 decomposition is several times faster; near-singular matrices, where its
    // smallest eigenvalue loses accuracy, are redone with the iterative (QL) solver.
    Eigen::SelfAdjointEigenSolver<M> eig;
    eig.computeDirect(f);
    if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-8 * eig.eigenvalues()(f.rows() - 1)))
      eig.compute(f);
    const auto& ev = eig.eigenvalues();  // ascending
    const double lmax = ev(ev.size() - 1);
    const double lmin = ev(0);
    out.condition = lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity();
    out.weak_direction.setZero();
    out.weak_direction.head(f.rows()) = eig.eigenvectors().col(0);
    if (!(lmax > 0.0) || !(lmin > lmax * 1e-14) || out.condition > max_condition * max_condition) {
      out.status = SolveStatus::kDegenerateGeometry;
      cov_block.setConstant(kNaN);
      return;
    }
    if (out.condition > max_condition) out.flags |= fix_flag::kWeakGeometry;
    cov_block = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  };
  if (dims == 2) {
    Mat2 f = information.topLeftCorner<2, 2>();
    Mat2 c;
    analyse(f, c);
    out.cov.topLeftCorner<2, 2>() = c;
  } else {
    Mat3 c;
    analyse(information, c);
    out.cov = c;
  }
  return out;
}

PointQuality evaluate_point(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p,
                            const SolveOptions& options) {
  PointQuality q;
  models::LinearSystem sys;
  models::linearize(anchors, m, p, sys);
  RowsSquare cov;
  models::noise_covariance(m, options.noise, cov);
  q.rows = sys.rows - sys.invalid_rows;
  q.residual_rms = sys.rows > 0 ? std::sqrt(sys.residual.squaredNorm() / std::max(1, q.rows)) : kNaN;
  models::Whitener w;
  if (!w.reset(cov)) {
    q.noise_ok = false;
    q.geometry.status = SolveStatus::kInvalidInput;
    return q;
  }
  w.apply(sys.jacobian, sys.residual);
  q.chi2 = sys.residual.squaredNorm();
  const Mat3 info = sys.jacobian.transpose() * sys.jacobian;
  q.geometry = check_information(info, options.fixed_height ? 2 : 3, options.max_condition);
  return q;
}

void finish_result(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& options,
                   SolveResult& result) {
  if (options.position_only) {
    result.status = result.p.allFinite() ? SolveStatus::kOk : SolveStatus::kNoSolution;
    if (options.fixed_height) result.flags |= fix_flag::kFixedHeight;
    return;
  }
  const PointQuality q = evaluate_point(anchors, m, result.p, options);
  result.residual_rms = q.residual_rms;
  result.chi2 = q.chi2;
  result.dof = q.rows - (options.fixed_height ? 2 : 3);
  result.flags |= q.geometry.flags;
  result.weak_direction = q.geometry.weak_direction;
  result.cov = q.geometry.cov;
  if (options.fixed_height) result.flags |= fix_flag::kFixedHeight;
  if (!q.noise_ok) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "noise covariance is not positive definite (redundant correlated TDOAs?)";
    return;
  }
  if (q.geometry.status != SolveStatus::kOk) {
    result.status = q.geometry.status;
    result.message = "degenerate geometry: a direction is unobservable (see weak_direction)";
    return;
  }
  // Where the fix lies relative to the anchors it used: outside their bounding box (grown by 10 % of
  // its size, at least 0.5 m) is flagged; absurdly far away is a divergence, not a position.
  {
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    auto add = [&](int i) {
      lo = lo.cwiseMin(anchors.position(i));
      hi = hi.cwiseMax(anchors.position(i));
    };
    models::for_each_anchor(m, add);
    const double size = std::max((hi - lo).norm(), 1.0);
    const Vec3 margin = Vec3::Constant(std::max(0.1 * size, 0.5));
    Vec3 p = result.p;
    if (options.fixed_height) p.z() = std::clamp(p.z(), lo.z(), hi.z());
    if ((p.array() < (lo - margin).array()).any() || (p.array() > (hi + margin).array()).any())
      result.flags |= fix_flag::kOutsideHull;
    if ((p - 0.5 * (lo + hi)).norm() > kMaxDistanceFactor * size) {
      result.status = SolveStatus::kNoConvergence;
      result.message =
          "solution diverged far outside the site (more than 3x the anchor extent from their centre)";
      return;
    }
  }
  // A chi² far above its dof means the noise model does not explain the data (NLOS, wrong anchors).
  if (result.dof > 0 && q.chi2 > result.dof + 6.0 * std::sqrt(2.0 * result.dof) + 10.0)
    result.flags |= fix_flag::kHighResidual;
  result.status = SolveStatus::kOk;
}

}  // namespace rtls
