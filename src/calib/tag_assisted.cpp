#include "rtls/calib/tag_assisted.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "calib/ceres_loss.hpp"
#include "calib/model_cost.hpp"
#include "rtls/calib/anchor_modes.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::calib {
namespace {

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

// The bundle adjustment's parameters and the bookkeeping of its measurement blocks.
struct Bundle {
  ceres::Problem problem;
  std::vector<Block> a;         // anchor positions
  std::vector<double> off;      // per-anchor range offsets
  std::vector<Block> p;         // path positions, one per used epoch
  std::vector<int> free;        // anchors with a position to estimate
  Eigen::VectorXd prior_sigma;  // their prior σ, 3 per free anchor
  std::vector<ceres::ResidualBlockId> meas_blocks;
  std::vector<double> meas_sigma;
};

// Anchor and offset blocks with their priors; anchors with σ ≤ 0 are held.
void add_anchor_blocks(Bundle& b, const AnchorSet& initial, const TagAssistedOptions& o, bool any_tdoa) {
  const int n = initial.size();
  b.prior_sigma.resize(3 * n);
  for (int i = 0; i < n; ++i) {
    double* ai = b.a[static_cast<size_t>(i)].data();
    double* oi = &b.off[static_cast<size_t>(i)];
    b.problem.AddParameterBlock(ai, 3);
    b.problem.AddParameterBlock(oi, 1);
    // TDOAs see offset differences only: the first offset is the gauge unless a prior holds them.
    if (!o.estimate_offsets || (i == 0 && any_tdoa && o.offset_sigma <= 0))
      b.problem.SetParameterBlockConstant(oi);
    else if (o.offset_sigma > 0)
      b.problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<OffsetPriorResidual, 1, 1>(new OffsetPriorResidual{o.offset_sigma}),
          nullptr, oi);
    const double s = o.anchor_sigma.empty() ? o.prior_sigma : o.anchor_sigma[static_cast<size_t>(i)];
    if (s <= 0) {
      b.problem.SetParameterBlockConstant(ai);
      continue;
    }
    const Vec3 sigma(s, s, o.height_sigma > 0 ? o.height_sigma : s);
    b.prior_sigma.segment<3>(3 * static_cast<Eigen::Index>(b.free.size())) = sigma;
    b.free.push_back(i);
    b.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<AnchorPriorResidual, 3, 3>(
                                   new AnchorPriorResidual{initial.position(i), sigma}),
                               nullptr, ai);
  }
  b.prior_sigma.conservativeResize(3 * static_cast<Eigen::Index>(b.free.size()));
}

// Per used epoch: its path block with the weak site prior, its measurements and the motion prior.
void add_path_blocks(Bundle& b, const std::vector<PathEpoch>& used, const TagAssistedOptions& o) {
  for (size_t k = 0; k < used.size(); ++k) {
    double* pk = b.p[k].data();
    const Epoch& e = *used[k].e;
    b.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SitePriorResidual, 3, 3>(
                                   new SitePriorResidual{Vec3(b.p[k][0], b.p[k][1], b.p[k][2])}),
                               nullptr, pk);
    // Every scalar measurement through its kind's model (calib/model_cost.hpp): the tag position, the
    // anchors it involves and their range offsets are the parameters. The statistics below are per row,
    // so kinds of several rows (AoA pairs) are not used here.
    models::for_each_measurement(e, [&](const auto& m, int) {
      using K = std::remove_cvref_t<decltype(m)>;
      if constexpr (models::Model<K>::kRows == 1) {
        const double s = models::sigma_of(m, o.noise);
        std::vector<double*> blocks{pk};
        const auto idx = models::Model<K>::anchors(m);
        for (int i : idx) blocks.push_back(b.a[static_cast<size_t>(i)].data());
        for (int i : idx) blocks.push_back(&b.off[static_cast<size_t>(i)]);
        b.meas_blocks.push_back(b.problem.AddResidualBlock(new MeasurementCost<K>(m, s, true),
                                                           make_ceres_loss(o.loss, o.loss_scale), blocks));
        b.meas_sigma.push_back(s);
      }
    });
    if (o.smooth_sigma > 0 && k > 0 && used[k - 1].flight == used[k].flight) {
      const double dt = std::max(1e-3, e.t - used[k - 1].e->t);
      b.problem.AddResidualBlock(new ceres::AutoDiffCostFunction<MotionResidual, 3, 3, 3>(
                                     new MotionResidual{1.0 / (o.smooth_sigma * dt)}),
                                 nullptr, b.p[k - 1].data(), pk);
    }
  }
}

// RMS (m) of the measurement residuals, inliers only (|e| < 3 loss scales).
double measurement_rms(Bundle& b, double loss_scale) {
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = b.meas_blocks;
  eo.apply_loss_function = false;
  std::vector<double> r;
  b.problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
  double ss = 0;
  int m = 0;
  for (size_t k = 0; k < r.size(); ++k) {
    const double e = r[k] * b.meas_sigma[k];
    if (std::abs(r[k]) < 3 * loss_scale) {
      ss += e * e;
      ++m;
    }
  }
  return m > 0 ? std::sqrt(ss / m) : 0.0;
}

// Which anchor modes the data measured (docs/calibration.md): ratios and sensitivities into res, the
// modes to keep and the whitened variance of each.
void weigh_modes(const Bundle& b, const AnchorModes& modes, const TagAssistedOptions& o,
                 std::vector<bool>& keep, Eigen::VectorXd& whitened_var, TagAssistedResult& res) {
  double ss = 0;
  for (double s : b.meas_sigma) ss += s * s;
  const Eigen::VectorXd sens = mode_sensitivity(modes, static_cast<int>(b.meas_sigma.size()),
                                                std::sqrt(ss / static_cast<double>(b.meas_sigma.size())));
  res.mode_ratio.assign(modes.ratio.data(), modes.ratio.data() + modes.ratio.size());
  res.mode_sensitivity.assign(sens.data(), sens.data() + sens.size());
  whitened_var.resize(sens.size());
  for (Eigen::Index j = 0; j < sens.size(); ++j) {
    // β / s in metres against the prior σ along the mode's physical direction, |S v|.
    const double along = modes.scale.cwiseProduct(modes.basis.col(j)).norm();
    const double bias = o.systematic_error <= 0 ? 0.0
                        : sens[j] > 0           ? o.systematic_error / (sens[j] * along)
                                                : std::numeric_limits<double>::infinity();  // whitened
    keep.push_back(o.systematic_error <= 0 || bias < 1.0);
    whitened_var[j] = keep.back() ? 1.0 / (1.0 + modes.ratio[j]) + bias * bias : 1.0;
  }
  res.mode_moved = keep;
  res.modes_kept = static_cast<int>(std::count(keep.begin(), keep.end(), true));
  res.modes = modes;
}

// Moves the free anchors only along the kept modes, holds them, and re-solves paths and offsets.
bool hold_unmeasured_modes(Bundle& b, const AnchorSet& initial, const AnchorModes& modes,
                           const std::vector<bool>& keep, const ceres::Solver::Options& opt,
                           ceres::Solver::Summary& summary) {
  Eigen::VectorXd delta(b.prior_sigma.size());
  for (size_t j = 0; j < b.free.size(); ++j)
    for (int k = 0; k < 3; ++k)
      delta[3 * static_cast<Eigen::Index>(j) + k] =
          b.a[static_cast<size_t>(b.free[j])][static_cast<size_t>(k)] - initial.position(b.free[j])[k];
  const Eigen::VectorXd moved = project_move(modes, delta, keep);
  for (size_t j = 0; j < b.free.size(); ++j) {
    double* aj = b.a[static_cast<size_t>(b.free[j])].data();
    for (int k = 0; k < 3; ++k)
      aj[k] = initial.position(b.free[j])[k] + moved[3 * static_cast<Eigen::Index>(j) + k];
    b.problem.SetParameterBlockConstant(aj);
  }
  ceres::Solve(opt, &b.problem, &summary);
  return summary.IsSolutionUsable();
}

void fill_result(const Bundle& b, const AnchorSet& initial, const std::vector<PathEpoch>& used,
                 const Eigen::MatrixXd& cov, TagAssistedResult& res) {
  const int n = initial.size();
  std::vector<Anchor> out;
  for (int i = 0; i < n; ++i) {
    const Block& ai = b.a[static_cast<size_t>(i)];
    out.push_back({initial[i].id, Vec3(ai[0], ai[1], ai[2]), initial[i].antenna_delay});
  }
  res.anchors = AnchorSet(std::move(out));
  res.anchor_cov.assign(static_cast<size_t>(n), Mat3::Zero());
  for (size_t j = 0; j < b.free.size(); ++j)
    res.anchor_cov[static_cast<size_t>(b.free[j])] =
        cov.size() > 0
            ? Mat3(cov.block<3, 3>(3 * static_cast<Eigen::Index>(j), 3 * static_cast<Eigen::Index>(j)))
            : nan_mat3();
  res.offsets = b.off;
  for (size_t k = 0; k < used.size(); ++k) {
    res.t.push_back(used[k].e->t);
    res.flight.push_back(used[k].flight);
    res.path.emplace_back(b.p[k][0], b.p[k][1], b.p[k][2]);
  }
  res.epochs_used = static_cast<int>(used.size());
  res.measurements_used = static_cast<int>(b.meas_blocks.size());
  res.ok = true;
}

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
  Bundle b;
  b.a.resize(static_cast<size_t>(n));
  b.off.assign(static_cast<size_t>(n), 0.0);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) b.a[static_cast<size_t>(i)][static_cast<size_t>(k)] = initial.position(i)[k];
  const std::vector<PathEpoch> used = start_path(initial, flights, o, b.p);
  if (used.size() < 3) {
    res.message = fmt::format("only {} epochs could be solved with the initial anchors", used.size());
    return res;
  }
  const bool any_tdoa =
      std::any_of(used.begin(), used.end(), [](const PathEpoch& u) { return !u.e->tdoas.empty(); });
  add_anchor_blocks(b, initial, o, any_tdoa);
  add_path_blocks(b, used, o);
  res.rms_before = measurement_rms(b, o.loss_scale);
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_SCHUR;
  opt.max_num_iterations = o.max_iterations;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &b.problem, &summary);
  if (!summary.IsSolutionUsable()) {
    res.message = "bundle adjustment failed: " + summary.message;
    return res;
  }
  Eigen::MatrixXd cov = b.free.empty() ? Eigen::MatrixXd() : anchor_block_covariance(b.problem, b.a, b.free);
  const std::optional<AnchorModes> modes =
      cov.size() > 0 ? anchor_modes(cov, b.prior_sigma) : std::optional<AnchorModes>();
  std::vector<bool> keep;
  Eigen::VectorXd whitened_var;
  if (modes) weigh_modes(b, *modes, o, keep, whitened_var, res);
  if (o.systematic_error > 0 && !b.free.empty()) {
    if (!modes) {
      res.message = "cannot compute the anchor covariance, so the modes to hold are unknown";
      return res;
    }
    if (!hold_unmeasured_modes(b, initial, *modes, keep, opt, summary)) {
      res.message = "path re-solve failed: " + summary.message;
      return res;
    }
    cov = mode_covariance(*modes, whitened_var);
  }
  res.rms_after = measurement_rms(b, o.loss_scale);
  fill_result(b, initial, used, cov, res);
  return res;
}

}  // namespace

}  // namespace rtls::calib
