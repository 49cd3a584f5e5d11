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

struct Problem {
  const AnchorSet& anchors;
  const MeasurementView& m;
  const models::Whitener& whitener;
  int n;  // unknowns: 2 with a fixed height, else 3
};

enum class StepOutcome { kAccepted, kNoDescent, kSingular };

// Solves (JᵀJ) δ = Jᵀr on the first n coordinates; false when the normal matrix is singular.
bool normal_step(const Mat3& h, const Vec3& g, int n, Vec3& delta) {
  delta.setZero();
  if (n == 2) {
    Eigen::LLT<Mat2> llt(h.topLeftCorner<2, 2>());
    if (!usable(llt)) return false;
    delta.head<2>() = llt.solve(g.head<2>());
  } else {
    Eigen::LLT<Mat3> llt(h);
    if (!usable(llt)) return false;
    delta = llt.solve(g);
  }
  return true;
}

// Plain GN takes the full step; halve it only if the cost would grow (keeps far starts sane). `trial`
// holds the system linearised at the accepted point, for the next iteration.
StepOutcome gauss_newton_step(const Problem& pr, const Vec3& p, double cost, const Mat3& h, const Vec3& g,
                              models::LinearSystem& trial, Vec3& delta, double& trial_cost) {
  if (!normal_step(h, g, pr.n, delta)) return StepOutcome::kSingular;
  for (int halving = 0; halving < 8; ++halving) {
    const double c = whitened_system(pr.anchors, pr.m, pr.whitener, p + delta, trial);
    if (std::isfinite(c) && c <= cost * (1.0 + 1e-12)) {
      trial_cost = c;
      return StepOutcome::kAccepted;
    }
    delta *= 0.5;
  }
  return StepOutcome::kNoDescent;
}

// Marquardt's scaled damping: λ shrinks tenfold after an accepted step and grows tenfold after a rejected
// one.
StepOutcome levenberg_marquardt_step(const Problem& pr, const Vec3& p, double cost, const Mat3& h,
                                     const Vec3& g, double& lambda, models::LinearSystem& trial, Vec3& delta,
                                     double& trial_cost) {
  for (int attempt = 0; attempt < 12; ++attempt) {
    Mat3 a = h;
    for (int i = 0; i < pr.n; ++i) a(i, i) += lambda * std::max(h(i, i), 1e-12);
    delta.setZero();
    if (pr.n == 2)
      delta.head<2>() = a.topLeftCorner<2, 2>().llt().solve(g.head<2>());
    else
      delta = a.llt().solve(g);
    const double c = whitened_system(pr.anchors, pr.m, pr.whitener, p + delta, trial);
    if (std::isfinite(c) && c <= cost) {
      lambda = std::max(lambda * 0.1, 1e-12);
      trial_cost = c;
      return StepOutcome::kAccepted;
    }
    lambda *= 10.0;
  }
  return StepOutcome::kNoDescent;
}

IterationReport& non_finite(IterationReport& rep) {
  rep.status = SolveStatus::kNoConvergence;
  rep.message = "iteration produced a non-finite position";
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
  const Problem pr{anchors, m, whitener, unknowns(options)};
  Vec3 p = p0;
  if (options.fixed_height) p.z() = *options.fixed_height;
  // Two buffers: the system at p and the one at the trial point; an accepted step swaps their roles.
  models::LinearSystem buffers[2];
  models::LinearSystem* sys = &buffers[0];
  models::LinearSystem* trial = &buffers[1];
  double cost = whitened_system(anchors, m, whitener, p, *sys);
  double lambda = 1e-3;
  for (int it = 0; it < options.max_iterations; ++it) {
    rep.iterations = it + 1;
    const Mat3 h = sys->jacobian.transpose() * sys->jacobian;
    const Vec3 g = sys->jacobian.transpose() * sys->residual;
    Vec3 delta = Vec3::Zero();
    double trial_cost = cost;
    const StepOutcome outcome =
        step == Step::kGaussNewton
            ? gauss_newton_step(pr, p, cost, h, g, *trial, delta, trial_cost)
            : levenberg_marquardt_step(pr, p, cost, h, g, lambda, *trial, delta, trial_cost);
    if (outcome == StepOutcome::kSingular) return degenerate(rep, p);
    if (outcome == StepOutcome::kNoDescent) {
      // LM found no descent even with heavy damping: at a minimum to machine precision. GN's halved
      // steps failing says less, so it does not claim convergence.
      rep.converged = step == Step::kLevenbergMarquardt;
      break;
    }
    p += delta;
    if (!p.allFinite()) return non_finite(rep);
    std::swap(sys, trial);
    cost = trial_cost;
    if (delta.norm() < options.tolerance) {
      rep.converged = true;
      break;
    }
  }
  rep.p = p;
  if (!p.allFinite()) non_finite(rep);
  return rep;
}

}  // namespace rtls::detail
