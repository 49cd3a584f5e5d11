#include "iterative.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <utility>

#include "rtls/solve/geometry.hpp"

namespace rtls::detail {

uint64_t all_used(const MeasurementView& m) {
  const int n = m.count();
  return n >= 64 ? ~uint64_t{0} : ((uint64_t{1} << n) - 1);
}

bool precheck(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o,
              SolveResult& result) {
  if (auto bad = check_input(anchors, m, o)) {
    result = *bad;
    return false;
  }
  if (m.rows() < unknowns(o)) {
    result.status = SolveStatus::kTooFewMeasurements;
    result.message = o.fixed_height ? "need at least 2 measurement rows for a 2D fix"
                                    : "need at least 3 measurement rows for a 3D fix";
    return false;
  }
  return true;
}

namespace {

// Whitened J and r at p; returns the cost ½‖r‖².
double whitened_system(const AnchorSet& anchors, const MeasurementView& m, const models::Whitener& w,
                       const Vec3& p, models::LinearSystem& sys) {
  models::linearize(anchors, m, p, sys);
  w.apply(sys.jacobian, sys.residual);
  return 0.5 * sys.residual.squaredNorm();
}

// A Cholesky factor of the normal matrix that exists and whose pivots (diag(L)²) span less than 1e14:
// otherwise a direction is not determined by the measurements.
template <typename Llt>
bool usable(const Llt& llt) {
  if (llt.info() != Eigen::Success) return false;
  const auto d = llt.matrixLLT().diagonal().array().square();
  return d.minCoeff() > 1e-14 * d.maxCoeff();
}

IterationReport& degenerate(IterationReport& rep, const Vec3& p) {
  rep.status = SolveStatus::kDegenerateGeometry;
  rep.message = "normal matrix is singular: the measurements do not determine every coordinate";
  rep.p = p;
  return rep;
}

}  // namespace

IterationReport iterate(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& options,
                        const Vec3& p0, Step step) {
  IterationReport rep;
  RowsSquare q;
  models::noise_covariance(m, options.noise, q);
  models::Whitener whitener;
  if (!whitener.reset(q)) {
    rep.status = SolveStatus::kInvalidInput;
    rep.message = "noise covariance is not positive definite (redundant correlated TDOAs?)";
    return rep;
  }
  const int n = unknowns(options);
  Vec3 p = p0;
  if (options.fixed_height) p.z() = *options.fixed_height;
  // Two buffers: the system at p and the one at the trial point; an accepted step swaps their roles.
  models::LinearSystem buffers[2];
  models::LinearSystem* sys_ptr = &buffers[0];
  models::LinearSystem* trial_ptr = &buffers[1];
  double cost = whitened_system(anchors, m, whitener, p, *sys_ptr);
  double trial_cost = cost;
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    rep.iterations = it + 1;
    const models::LinearSystem& sys = *sys_ptr;
    models::LinearSystem& trial = *trial_ptr;
    const Mat3 h_full = sys.jacobian.transpose() * sys.jacobian;
    const Vec3 g_full = sys.jacobian.transpose() * sys.residual;
    Vec3 delta = Vec3::Zero();
    bool accepted = false;
    if (step == Step::kGaussNewton) {
      if (n == 2) {
        Eigen::LLT<Mat2> llt(h_full.topLeftCorner<2, 2>());
        if (!usable(llt)) return degenerate(rep, p);
        delta.head<2>() = llt.solve(g_full.head<2>());
      } else {
        Eigen::LLT<Mat3> llt(h_full);
        if (!usable(llt)) return degenerate(rep, p);
        delta = llt.solve(g_full);
      }
      // Plain GN takes the full step; halve it only if the cost would grow (keeps far starts sane).
      // The system linearised at the accepted point is kept for the next iteration.
      for (int halving = 0; halving < 8; ++halving) {
        const double c = whitened_system(anchors, m, whitener, p + delta, trial);
        if (std::isfinite(c) && c <= cost * (1.0 + 1e-12)) {
          accepted = true;
          trial_cost = c;
          break;
        }
        delta *= 0.5;
      }
      if (!accepted) break;
    } else {
      for (int attempt = 0; attempt < 12; ++attempt) {
        Mat3 a = h_full;
        for (int i = 0; i < n; ++i) a(i, i) += lambda * std::max(h_full(i, i), 1e-12);
        if (n == 2) {
          delta.setZero();
          delta.head<2>() = a.topLeftCorner<2, 2>().llt().solve(g_full.head<2>());
        } else {
          delta = a.llt().solve(g_full);
        }
        const double c = whitened_system(anchors, m, whitener, p + delta, trial);
        if (std::isfinite(c) && c <= cost) {
          lambda = std::max(lambda * 0.1, 1e-12);
          accepted = true;
          trial_cost = c;
          break;
        }
        lambda *= 10.0;
      }
      if (!accepted) {
        rep.converged = true;  // no descent direction left: at a minimum to machine precision
        break;
      }
    }
    p += delta;
    if (!p.allFinite()) {
      rep.status = SolveStatus::kNoConvergence;
      rep.message = "iteration produced a non-finite position";
      return rep;
    }
    std::swap(sys_ptr, trial_ptr);
    cost = trial_cost;
    if (delta.norm() < options.tolerance) {
      rep.converged = true;
      break;
    }
  }
  rep.p = p;
  if (!p.allFinite()) {
    rep.status = SolveStatus::kNoConvergence;
    rep.message = "iteration produced a non-finite position";
  }
  return rep;
}

}  // namespace rtls::detail
