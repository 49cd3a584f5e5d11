#include "rtls/calib/tag_assisted.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "rtls/calib/anchor_modes.hpp"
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
  Vec3 a0, sigma;
  template <typename T>
  bool operator()(const T* a, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (a[k] - T(a0[k])) / T(sigma[k]);
    return true;
  }
};

struct OffsetPriorResidual {
  double sigma;
  template <typename T>
  bool operator()(const T* o, T* r) const {
    r[0] = o[0] / T(sigma);
    return true;
  }
};

// A weak prior holding a path position inside the site: it changes no estimate (σ = 10 m against
// decimetre measurements) but keeps the covariance defined for an epoch whose measurements the robust
// loss has down-weighted to (almost) nothing.
struct SitePriorResidual {
  Vec3 p0;
  template <typename T>
  bool operator()(const T* p, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p[k] - T(p0[k])) / T(kSiteSigma);
    return true;
  }
  static constexpr double kSiteSigma = 10.0;  // m
};

struct MotionResidual {
  double scale;  // 1 / (σ_v Δt)
  template <typename T>
  bool operator()(const T* p0, const T* p1, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (p1[k] - p0[k]) * T(scale);
    return true;
  }
};

using Block = std::array<double, 3>;

// One usable epoch: its measurements, the flight it belongs to and its path block.
struct PathEpoch {
  const Epoch* e;
  int flight;
};

// Epochs the one-shot solvers can start on the initial anchors (every stride-th per flight).
std::vector<PathEpoch> start_path(const AnchorSet& initial, std::span<const std::span<const Epoch>> flights,
                                  const TagAssistedOptions& o, std::vector<Block>& p) {
  std::vector<PathEpoch> used;
  SolveOptions so;
  so.noise = o.noise;
  for (size_t f = 0; f < flights.size(); ++f) {
    int n = 0;
    for (const Epoch& e : flights[f]) {
      if (models::validate(initial, e.view()) != nullptr) continue;
      const SolveResult s = solve_robust(initial, e.view(), so);
      if (!s.ok() || s.p.z() < o.min_height) continue;
      if (n++ % std::max(1, o.epoch_stride) != 0) continue;
      used.push_back({&e, static_cast<int>(f)});
      p.push_back({s.p.x(), s.p.y(), s.p.z()});
    }
  }
  return used;
}

// Full covariance of the free anchors (3m × 3m); empty if Ceres cannot compute it.
Eigen::MatrixXd anchor_block_covariance(ceres::Problem& problem, std::vector<Block>& a,
                                        const std::vector<int>& free) {
  std::vector<std::pair<const double*, const double*>> blocks;
  for (size_t i = 0; i < free.size(); ++i)
    for (size_t j = i; j < free.size(); ++j)
      blocks.emplace_back(a[static_cast<size_t>(free[i])].data(), a[static_cast<size_t>(free[j])].data());
  ceres::Covariance::Options co;
  ceres::Covariance cov(co);
  if (!cov.Compute(blocks, &problem)) return {};
  const auto m = static_cast<Eigen::Index>(free.size());
  Eigen::MatrixXd c(3 * m, 3 * m);
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i; j < m; ++j) {
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> b;
      cov.GetCovarianceBlock(a[static_cast<size_t>(free[static_cast<size_t>(i)])].data(),
                             a[static_cast<size_t>(free[static_cast<size_t>(j)])].data(), b.data());
      c.block<3, 3>(3 * i, 3 * j) = b;
      c.block<3, 3>(3 * j, 3 * i) = b.transpose();
    }
  return c;
}

}  // namespace

namespace {
TagAssistedResult refine_flights(const AnchorSet& initial, std::span<const std::span<const Epoch>> flights,
                                 const TagAssistedOptions& o);
}  // namespace

TagAssistedResult refine_with_tag(const AnchorSet& initial, std::span<const Epoch> epochs,
                                  const TagAssistedOptions& o) {
  const std::span<const Epoch> one[] = {epochs};
  return refine_flights(initial, one, o);
}

TagAssistedResult refine_with_tag(const AnchorSet& initial, std::span<const std::vector<Epoch>> flights,
                                  const TagAssistedOptions& o) {
  // Views, not copies: a flight is thousands of epochs.
  const std::vector<std::span<const Epoch>> views(flights.begin(), flights.end());
  return refine_flights(initial, views, o);
}

namespace {
TagAssistedResult refine_flights(const AnchorSet& initial, std::span<const std::span<const Epoch>> flights,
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
  std::vector<Block> a(static_cast<size_t>(n));
  std::vector<double> off(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) a[static_cast<size_t>(i)][static_cast<size_t>(k)] = initial.position(i)[k];
  std::vector<Block> p;
  const std::vector<PathEpoch> used = start_path(initial, flights, o, p);
  if (used.size() < 3) {
    res.message = fmt::format("only {} epochs could be solved with the initial anchors", used.size());
    return res;
  }
  const bool any_tdoa =
      std::any_of(used.begin(), used.end(), [](const PathEpoch& u) { return !u.e->tdoas.empty(); });
  ceres::Problem problem;
  std::vector<int> free;
  Eigen::VectorXd prior_sigma(3 * n);
  for (int i = 0; i < n; ++i) {
    double* ai = a[static_cast<size_t>(i)].data();
    double* oi = &off[static_cast<size_t>(i)];
    problem.AddParameterBlock(ai, 3);
    problem.AddParameterBlock(oi, 1);
    if (!o.estimate_offsets || (i == 0 && any_tdoa && o.offset_sigma <= 0))
      problem.SetParameterBlockConstant(oi);
    else if (o.offset_sigma > 0)
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<OffsetPriorResidual, 1, 1>(new OffsetPriorResidual{o.offset_sigma}),
          nullptr, oi);
    const double s = o.anchor_sigma.empty() ? o.prior_sigma : o.anchor_sigma[static_cast<size_t>(i)];
    if (s <= 0) {
      problem.SetParameterBlockConstant(ai);
      continue;
    }
    const Vec3 sigma(s, s, o.height_sigma > 0 ? o.height_sigma : s);
    prior_sigma.segment<3>(3 * static_cast<Eigen::Index>(free.size())) = sigma;
    free.push_back(i);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AnchorPriorResidual, 3, 3>(
                                 new AnchorPriorResidual{initial.position(i), sigma}),
                             nullptr, ai);
  }
  prior_sigma.conservativeResize(3 * static_cast<Eigen::Index>(free.size()));
  std::vector<ceres::ResidualBlockId> meas_blocks;
  std::vector<double> meas_sigma;
  for (size_t k = 0; k < used.size(); ++k) {
    double* pk = p[k].data();
    const Epoch& e = *used[k].e;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SitePriorResidual, 3, 3>(
                                 new SitePriorResidual{Vec3(p[k][0], p[k][1], p[k][2])}),
                             nullptr, pk);
    for (const RangeMeas& r : e.ranges) {
      const double s = models::effective_sigma(r.sigma, o.noise.range_sigma, r.weight);
      meas_blocks.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RangeResidual, 1, 3, 3, 1>(new RangeResidual{r.range, s}),
          new ceres::CauchyLoss(o.loss_scale), pk, a[static_cast<size_t>(r.anchor)].data(),
          &off[static_cast<size_t>(r.anchor)]));
      meas_sigma.push_back(s);
    }
    for (const TdoaMeas& t : e.tdoas) {
      const double s = models::effective_sigma(t.sigma, o.noise.tdoa_sigma, t.weight);
      meas_blocks.push_back(problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<TdoaResidual, 1, 3, 3, 3, 1, 1>(new TdoaResidual{t.ddiff, s}),
          new ceres::CauchyLoss(o.loss_scale), pk, a[static_cast<size_t>(t.anchor_a)].data(),
          a[static_cast<size_t>(t.anchor_b)].data(), &off[static_cast<size_t>(t.anchor_a)],
          &off[static_cast<size_t>(t.anchor_b)]));
      meas_sigma.push_back(s);
    }
    if (o.smooth_sigma > 0 && k > 0 && used[k - 1].flight == used[k].flight) {
      const double dt = std::max(1e-3, e.t - used[k - 1].e->t);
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
  Eigen::MatrixXd cov = free.empty() ? Eigen::MatrixXd() : anchor_block_covariance(problem, a, free);
  const std::optional<AnchorModes> modes =
      cov.size() > 0 ? anchor_modes(cov, prior_sigma) : std::optional<AnchorModes>();
  std::vector<bool> keep;
  Eigen::VectorXd whitened_var;
  if (modes) {
    double ss = 0;
    for (double s : meas_sigma) ss += s * s;
    const Eigen::VectorXd sens = mode_sensitivity(*modes, static_cast<int>(meas_sigma.size()),
                                                  std::sqrt(ss / static_cast<double>(meas_sigma.size())));
    res.mode_ratio.assign(modes->ratio.data(), modes->ratio.data() + modes->ratio.size());
    res.mode_sensitivity.assign(sens.data(), sens.data() + sens.size());
    whitened_var.resize(sens.size());
    for (Eigen::Index j = 0; j < sens.size(); ++j) {
      // β / s in metres against the prior σ along the mode's physical direction, |S v|.
      const double along = modes->scale.cwiseProduct(modes->basis.col(j)).norm();
      const double bias = o.systematic_error <= 0 ? 0.0
                          : sens[j] > 0           ? o.systematic_error / (sens[j] * along)
                                                  : std::numeric_limits<double>::infinity();  // whitened
      keep.push_back(o.systematic_error <= 0 || bias < 1.0);
      whitened_var[j] = keep.back() ? 1.0 / (1.0 + modes->ratio[j]) + bias * bias : 1.0;
    }
    res.mode_moved = keep;
    res.modes_kept = static_cast<int>(std::count(keep.begin(), keep.end(), true));
    res.modes = modes;
  }
  if (o.systematic_error > 0 && !free.empty()) {
    if (!modes) {
      res.message = "cannot compute the anchor covariance, so the modes to hold are unknown";
      return res;
    }
    // Move only along the measured modes, then re-solve the paths (and offsets) on those anchors.
    Eigen::VectorXd delta(prior_sigma.size());
    for (size_t j = 0; j < free.size(); ++j)
      for (int k = 0; k < 3; ++k)
        delta[3 * static_cast<Eigen::Index>(j) + k] =
            a[static_cast<size_t>(free[j])][static_cast<size_t>(k)] - initial.position(free[j])[k];
    const Eigen::VectorXd moved = project_move(*modes, delta, keep);
    for (size_t j = 0; j < free.size(); ++j) {
      double* aj = a[static_cast<size_t>(free[j])].data();
      for (int k = 0; k < 3; ++k)
        aj[k] = initial.position(free[j])[k] + moved[3 * static_cast<Eigen::Index>(j) + k];
      problem.SetParameterBlockConstant(aj);
    }
    ceres::Solve(opt, &problem, &summary);
    if (!summary.IsSolutionUsable()) {
      res.message = "path re-solve failed: " + summary.message;
      return res;
    }
    cov = mode_covariance(*modes, whitened_var);
  }
  res.rms_after = rms();
  std::vector<Anchor> out;
  for (int i = 0; i < n; ++i) {
    const Block& ai = a[static_cast<size_t>(i)];
    out.push_back({initial[i].id, Vec3(ai[0], ai[1], ai[2]), initial[i].antenna_delay});
  }
  res.anchors = AnchorSet(std::move(out));
  res.anchor_cov.assign(static_cast<size_t>(n), Mat3::Zero());
  for (size_t j = 0; j < free.size(); ++j)
    res.anchor_cov[static_cast<size_t>(free[j])] =
        cov.size() > 0
            ? Mat3(cov.block<3, 3>(3 * static_cast<Eigen::Index>(j), 3 * static_cast<Eigen::Index>(j)))
            : nan_mat3();
  res.offsets = off;
  for (size_t k = 0; k < used.size(); ++k) {
    res.t.push_back(used[k].e->t);
    res.flight.push_back(used[k].flight);
    res.path.emplace_back(p[k][0], p[k][1], p[k][2]);
  }
  res.epochs_used = static_cast<int>(used.size());
  res.measurements_used = static_cast<int>(meas_blocks.size());
  res.ok = true;
  return res;
}
}  // namespace

}  // namespace rtls::calib
