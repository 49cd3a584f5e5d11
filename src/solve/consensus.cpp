// Consensus one-shot fix: the start a track can believe after a divergence, a gap or an open gate.
//
// A blocked anchor spoils every measurement it takes part in, and an IRLS fit that starts near the wrong
// basin keeps it. The structure is that of RAIM fault detection and exclusion:
// - Detection: the robust fit to everything (from the closed-form guess and, when given, from
//   options.initial) is kept when its χ² over all measurements is within the 99.9 % quantile of its
//   degrees of freedom.
// - Exclusion: otherwise hypotheses are robust fits to subsets of anchors — all but one, all but two
//   (while at least unknowns + 2 rows stay and the anchors are few enough to enumerate) — from the same
//   starts, each scored over all the epoch's measurements by the truncated quadratic Σ min(u², c²)
//   (MSAC, u = |residual| / σ per row, c = 3). The winner's inliers (u ≤ c) are refitted, and the fix
//   says which measurements it kept.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "iterative.hpp"
#include "rtls/models/kinds.hpp"
#include "rtls/models/linear_system.hpp"
#include "rtls/solve/geometry.hpp"

namespace rtls {
namespace {

constexpr double kInlierBound = 3.0;  // σ: a measurement further off than this is not in the consensus
constexpr int kMaxPairAnchors = 12;   // above this, only leave-one-out (C(12, 2) = 66 pairs)

using Mask = uint64_t;  // bit i: measurement i (ranges, then TDOAs …) is kept

struct AnchorList {
  std::array<int, 2 * kMaxMeasurements> id{};
  int n = 0;
};

AnchorList anchors_of(const MeasurementView& m) {
  AnchorList out;
  models::for_each_anchor(m, [&](int a) {
    if (std::find(out.id.begin(), out.id.begin() + out.n, a) == out.id.begin() + out.n) out.id[out.n++] = a;
  });
  return out;
}

// The measurements that involve none of the excluded anchors (−1 = none).
Mask without(const MeasurementView& m, int ex1, int ex2) {
  Mask keep = 0;
  models::for_each_measurement(m, [&](const auto& x, int index) {
    for (int a : models::Model<std::remove_cvref_t<decltype(x)>>::anchors(x))
      if (a == ex1 || a == ex2) return;
    if (index < 64) keep |= Mask{1} << index;
  });
  return keep;
}

detail::MeasurementCopy subset(const MeasurementView& m, Mask keep) {
  detail::MeasurementCopy copy;
  int index = 0;
  for_each_kind(copy, m, [&](auto& out, const auto& list) {
    out.n = 0;
    for (size_t i = 0; i < list.size(); ++i, ++index)
      if (index < 64 && ((keep >> index) & 1u)) out.items[out.n++] = list[i];
  });
  return copy;
}

int rows_of_mask(const MeasurementView& m, Mask keep) {
  int rows = 0;
  models::for_each_measurement(m, [&](const auto& x, int index) {
    if (index < 64 && ((keep >> index) & 1u)) rows += std::remove_cvref_t<decltype(x)>::kRows;
  });
  return rows;
}

// Σ min(u², c²) over every row of m at p, and the measurements within c.
double msac(const AnchorSet& anchors, const MeasurementView& m, const NoiseModel& noise, const Vec3& p,
            Mask& inliers) {
  models::LinearSystem sys;
  models::linearize(anchors, m, p, sys);
  double cost = 0.0;
  int row = 0;
  inliers = 0;
  models::for_each_measurement(m, [&](const auto& x, int index) {
    constexpr int kRows = std::remove_cvref_t<decltype(x)>::kRows;
    const double s = models::sigma_of(x, noise);
    const double u = sys.residual.segment(row, kRows).norm() / (s * std::sqrt(double{kRows}));
    row += kRows;
    if (!std::isfinite(u)) {
      cost += kRows * kInlierBound * kInlierBound;
      return;
    }
    cost += kRows * std::min(u * u, kInlierBound * kInlierBound);
    if (u <= kInlierBound && index < 64) inliers |= Mask{1} << index;
  });
  return cost;
}

// χ² quantile at 99.9 % for dof degrees of freedom (Wilson–Hilferty; within 3 % of the exact value
// from 1 dof up).
double chi2_999(int dof) {
  const double k = std::max(1, dof);
  const double z = 3.0902;  // standard normal quantile at 0.999
  const double c = 1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k));
  return k * c * c * c;
}

}  // namespace

SolveResult solve_consensus(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  SolveResult result;
  if (!detail::precheck(anchors, m, o, result)) return result;
  const int need = detail::unknowns(o) + 2;  // rows a subset keeps: a fit with something left to check
  const AnchorList ids = anchors_of(m);
  const Mask all = m.count() >= 64 ? ~Mask{0} : (Mask{1} << m.count()) - 1;

  double best_cost = std::numeric_limits<double>::infinity();
  Vec3 best_p = nan_vec3();
  Mask best_inliers = 0;
  SolveOptions fit = o;
  fit.position_only = true;
  auto hypothesis = [&](Mask keep) {
    if (rows_of_mask(m, keep) < need) return;
    const detail::MeasurementCopy copy = subset(m, keep);
    for (int start = 0; start < (o.initial ? 2 : 1); ++start) {
      fit.initial = start == 0 ? std::nullopt : o.initial;
      const SolveResult r = solve_robust(anchors, copy.view(), fit);
      if (!r.ok() || !r.p.allFinite()) continue;
      Mask inliers = 0;
      const double cost = msac(anchors, m, o.noise, r.p, inliers);
      // Ties go to the earlier hypothesis: fewer anchors left out, the closed-form start.
      if (cost < best_cost - 1e-9) {
        best_cost = cost;
        best_p = r.p;
        best_inliers = inliers;
      }
    }
  };
  // Detection: the fit to everything, if its χ² over everything is plausible.
  SolveResult whole;
  double whole_chi2 = std::numeric_limits<double>::infinity();
  for (int start = 0; start < (o.initial ? 2 : 1); ++start) {
    SolveOptions from = o;
    from.initial = start == 0 ? std::nullopt : o.initial;
    SolveResult r = solve_robust(anchors, m, from);
    if (!r.ok() || !r.p.allFinite()) continue;
    const double chi2 = evaluate_point(anchors, m, r.p, o).chi2;
    if (chi2 < whole_chi2 - 1e-9) {
      whole_chi2 = chi2;
      whole = r;
    }
  }
  if (whole.ok() && whole_chi2 <= chi2_999(m.rows() - detail::unknowns(o))) return whole;

  // Exclusion.
  hypothesis(all);
  for (int i = 0; i < ids.n; ++i) hypothesis(without(m, ids.id[i], -1) & all);
  if (ids.n <= kMaxPairAnchors)
    for (int i = 0; i < ids.n; ++i)
      for (int j = i + 1; j < ids.n; ++j) hypothesis(without(m, ids.id[i], ids.id[j]) & all);

  if (!best_p.allFinite()) {
    // Too few rows for any checked hypothesis: the robust fit of everything is all there is.
    result = solve_robust(anchors, m, o);
    result.flags |= fix_flag::kFallback;
    return result;
  }
  // The consensus refitted; if it keeps too few rows to be checked, all measurements are refitted from it.
  const Mask keep = rows_of_mask(m, best_inliers) >= need ? best_inliers : all;
  const detail::MeasurementCopy copy = subset(m, keep);
  SolveOptions refit = o;
  refit.initial = best_p;
  result = solve_robust(anchors, copy.view(), refit);
  if (!result.ok()) return result;
  // The refit's used bits count the subset's measurements; map them back to the epoch's.
  Mask used = 0;
  int k = 0;
  for (int index = 0; index < std::min(m.count(), 64); ++index) {
    if (((keep >> index) & 1u) == 0) continue;
    if ((result.used >> k) & 1u) used |= Mask{1} << index;
    ++k;
  }
  result.used = used;
  if (keep != all) result.flags |= fix_flag::kOutliers;
  return result;
}

}  // namespace rtls
