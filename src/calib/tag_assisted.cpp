#include "rtls/calib/tag_assisted.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "rtls/models/linear_system.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::calib {
namespace {

template <typename T>
T dist(const T* p, const T* a) {
  const T dx = p[0] - a[0], dy = p[1] - a[1], dz = p[2] - a[2];
  return ceres::sqrt(dx * dx + dy * dy + dz * dz + T(1e-18));
}

struct RangeResidual {
  double range, sigma;
  template <typename T>
  bool operator()(const T* p, const T* a, const T* o, T* r) const {
    r[0] = (dist(p, a) + o[0] - T(range)) / T(sigma);
    return true;
  }
};

struct TdoaResidual {
  double ddiff, sigma;
  template <typename T>
  bool operator()(const T* p, const T* a, const T* b, const T* oa, const T* ob, T* r) const {
    r[0] = (dist(p, b) - dist(p, a) + ob[0] - oa[0] - T(ddiff)) / T(sigma);
    return true;
  }
};

struct AnchorPriorResidual {
  Vec3 a0;
  double sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (a[k] - T(a0[k])) / T(sigma);
    return true;
  }
};

struct MotionResidual {
  double scale;  // 1 / (σ_v Δt)
  template <typename T>
  bool operator()(const T* p0, const T* p1, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p1[k] - p0[k]) * T(scale);
    return true;
  }
};

}  // namespace

TagAssistedResult refine_with_tag(const AnchorSet& initial, std::span<const Epoch> epochs,
                                  const TagAssistedOptions& o) {
  TagAssistedResult res;
  const int n = initial.size();
  if (n < 4) {
    res.message = "need at least four anchors";
    return res;
  }
  if (!o.anchor_sigma.empty() && static_cast<int>(o.anchor_sigma.size()) != n) {
    res.message = fmt::format("anchor_sigma has {} entries for {} anchors", o.anchor_sigma.size(), n);
    return res;
  }
  std::vector<std::array<double, 3>> a(static_cast<size_t>(n));
  std::vector<double> off(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) a[static_cast<size_t>(i)][static_cast<size_t>(k)] = initial.position(i)[k];
  // Starts from the one-shot solvers.
  std::vector<const Epoch*> used;
  std::vector<std::array<double, 3>> p;
  SolveOptions so;
  so.noise = o.noise;
  for (const Epoch& e : epochs) {
    if (models::validate(initial, e.view()) != nullptr) continue;
    const SolveResult s = solve_robust(initial, e.view(), so);
    if (!s.ok() || s.p.z() < o.min_height) continue;
    used.push_back(&e);
    p.push_back({s.p.x(), s.p.y(), s.p.z()});
  }
  if (used.size() < 3) {
    res.message = fmt::format("only {} epochs could be solved with the initial anchors", used.size());
    return res;
  }
  ceres::Problem problem;
  for (int i = 0; i < n; ++i) {
    problem.AddParameterBlock(a[static_cast<size_t>(i)].data(), 3);
    problem.AddParameterBlock(&off[static_cast<size_t>(i)], 1);
    if (!o.estimate_offsets ||
        (i == 0 && std::any_of(used.begin(), used.end(), [](const Epoch* e) { return !e->tdoas.empty(); })))
      problem.SetParameterBlockConstant(&off[static_cast<size_t>(i)]);
    const double s = o.anchor_sigma.empty() ? o.prior_sigma : o.anchor_sigma[static_cast<size_t>(i)];
    if (s <= 0)
      problem.SetParameterBlockConstant(a[static_cast<size_t>(i)].data());
    else
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AnchorPriorResidual, 3, 3>(
                                   new AnchorPriorResidual{initial.position(i), s}),
                               nullptr, a[static_cast<size_t>(i)].data());
  }
  std::vector<ceres::ResidualBlockId> meas_blocks;
  std::vector<double> meas_sigma;
  for (size_t k = 0; k < used.size(); ++k) {
    double* pk = p[k].data();
    for (const RangeMeas& r : used[k]->ranges) {
      const double s = models::effective_sigma(r.sigma, o.noise.range_sigma, r.weight);
      meas_blocks.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RangeResidual, 1, 3, 3, 1>(new RangeResidual{r.range, s}),
          new ceres::CauchyLoss(o.loss_scale), pk, a[static_cast<size_t>(r.anchor)].data(),
          &off[static_cast<size_t>(r.anchor)]));
      meas_sigma.push_back(s);
    }
    for (const TdoaMeas& t : used[k]->tdoas) {
      const double s = models::effective_sigma(t.sigma, o.noise.tdoa_sigma, t.weight);
      meas_blocks.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TdoaResidual, 1, 3, 3, 3, 1, 1>(new TdoaResidual{t.ddiff, s}),
          new ceres::CauchyLoss(o.loss_scale), pk, a[static_cast<size_t>(t.anchor_a)].data(),
          a[static_cast<size_t>(t.anchor_b)].data(), &off[static_cast<size_t>(t.anchor_a)],
          &off[static_cast<size_t>(t.anchor_b)]));
      meas_sigma.push_back(s);
    }
    if (o.smooth_sigma > 0 && k > 0) {
      const double dt = std::max(1e-3, used[k]->t - used[k - 1]->t);
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotionResidual, 3, 3, 3>(
                                   new MotionResidual{1.0 / (o.smooth_sigma * dt)}),
                               nullptr, p[k - 1].data(), pk);
    }
  }
  auto rms = [&] {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = meas_blocks;
    eo.apply_loss_function = false;
    std::vector<double> r;
    problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
    double ss = 0;
    int m = 0;
    for (size_t k = 0; k < r.size(); ++k) {
      const double e = r[k] * meas_sigma[k];
      if (std::abs(r[k]) < 3 * o.loss_scale) {
        ss += e * e;
        ++m;
      }
    }
    return m > 0 ? std::sqrt(ss / m) : 0.0;
  };
  res.rms_before = rms();
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_SCHUR;
  opt.max_num_iterations = o.max_iterations;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    res.message = "bundle adjustment failed: " + summary.message;
    return res;
  }
  res.rms_after = rms();
  std::vector<Anchor> out;
  for (int i = 0; i < n; ++i)
    out.push_back(
        {initial[i].id,
         Vec3(a[static_cast<size_t>(i)][0], a[static_cast<size_t>(i)][1], a[static_cast<size_t>(i)][2]),
         initial[i].antenna_delay});
  res.anchors = AnchorSet(std::move(out));
  res.anchor_cov.assign(static_cast<size_t>(n), nan_mat3());
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (int i = 0; i < n; ++i)
    if (!problem.IsParameterBlockConstant(a[static_cast<size_t>(i)].data()))
      blocks.emplace_back(a[static_cast<size_t>(i)].data(), a[static_cast<size_t>(i)].data());
  if (cov.Compute(blocks, &problem)) {
    for (int i = 0; i < n; ++i) {
      if (problem.IsParameterBlockConstant(a[static_cast<size_t>(i)].data())) {
        res.anchor_cov[static_cast<size_t>(i)] = Mat3::Zero();
        continue;
      }
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c;
      cov.GetCovarianceBlock(a[static_cast<size_t>(i)].data(), a[static_cast<size_t>(i)].data(), c.data());
      res.anchor_cov[static_cast<size_t>(i)] = c;
    }
  }
  res.offsets = off;
  for (size_t k = 0; k < used.size(); ++k) {
    res.t.push_back(used[k]->t);
    res.path.emplace_back(p[k][0], p[k][1], p[k][2]);
  }
  res.epochs_used = static_cast<int>(used.size());
  res.measurements_used = static_cast<int>(meas_blocks.size());
  res.ok = true;
  return res;
}

}  // namespace rtls::calib
