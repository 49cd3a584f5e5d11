// Robust one-shot fix by iteratively reweighted least squares. Each measurement's residual, in units of
// its own σ, sets a weight w = ψ(u)/u of the chosen loss (models/robust_loss.hpp); the weights scale the
// measurement's information (σ/√w) and the GN step is taken on the reweighted, correctly correlated system.
// Redescending losses (Tukey, and in effect Cauchy) need a start that is not already pulled by the
// outlier, so they run after a Huber pass.
#include <algorithm>
#include <bit>
#include <cmath>

#include "iterative.hpp"
#include "rtls/models/kinds.hpp"
#include "rtls/solve/geometry.hpp"

namespace rtls {
namespace {

constexpr double kMinWeight =
    1e-8;  // a zero weight would be an invalid measurement; this one carries nothing

// Sets the weights of `copy` from the residuals at p; returns the largest weight change. A measurement of
// several rows (an AoA) is judged by the RMS of its whitened rows.
double reweight(const AnchorSet& anchors, const MeasurementView& original, const NoiseModel& noise, Loss loss,
                double k, const Vec3& p, detail::MeasurementCopy& copy) {
  models::LinearSystem sys;
  models::linearize(anchors, original, p, sys);
  double change = 0.0;
  int row = 0;
  for_each_kind(copy, original, [&](auto& copies, const auto& list) {
    using K = KindOf<decltype(list)>;
    constexpr int kRows = K::kRows;
    for (size_t i = 0; i < list.size(); ++i, row += kRows) {
      const double s = models::sigma_of(list[i], noise);
      const double u = sys.residual.segment(row, kRows).norm() / (s * std::sqrt(double{kRows}));
      const double base = list[i].weight;
      const double w = base * std::max(loss_weight(loss, u, k), kMinWeight);
      double& weight = copies[i].weight;
      change = std::max(change, std::abs(w - weight) / base);
      weight = w;
    }
  });
  return change;
}

uint64_t used_bits(const MeasurementView& original, const detail::MeasurementCopy& copy, int& downweighted) {
  uint64_t used = 0;
  int bit = 0;
  downweighted = 0;
  for_each_kind(copy, original, [&](const auto& copies, const auto& list) {
    for (size_t i = 0; i < list.size(); ++i, ++bit) {
      if (copies[i].weight >= 0.5 * list[i].weight)
        used |= uint64_t{1} << bit;
      else
        ++downweighted;
    }
  });
  return used;
}

}  // namespace

SolveResult solve_robust(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  SolveResult result;
  if (!detail::precheck(anchors, m, o, result)) return result;
  Vec3 p = o.initial ? *o.initial : initial_guess(anchors, m, o);
  if (!p.allFinite()) {
    result.status = SolveStatus::kInvalidInput;
    result.message = "initial guess is not finite";
    return result;
  }
  if (o.fixed_height) p.z() = *o.fixed_height;
  detail::MeasurementCopy copy(m);
  SolveOptions inner = o;
  inner.max_iterations = 3;
  const Loss passes[2] = {Loss::kHuber, o.loss};
  const int n_passes = o.loss == Loss::kHuber ? 1 : 2;
  bool converged = false;
  for (int pass = 0; pass < n_passes; ++pass) {
    const Loss loss = passes[pass];
    const double k = (pass == n_passes - 1 && o.loss_scale) ? *o.loss_scale : default_loss_scale(loss);
    converged = false;
    for (int outer = 0; outer < o.max_iterations; ++outer) {
      const double change = reweight(anchors, m, o.noise, loss, k, p, copy);
      const detail::IterationReport rep =
          detail::iterate(anchors, copy.view(), inner, p, detail::Step::kGaussNewton);
      result.iterations += rep.iterations;
      if (rep.status != SolveStatus::kOk) {
        result.status = rep.status;
        result.message = rep.message;
        return result;
      }
      const double step = (rep.p - p).norm();
      p = rep.p;
      if (step < o.tolerance && change < 1e-6) {
        converged = true;
        break;
      }
    }
  }
  int downweighted = 0;
  result.p = p;
  result.used = used_bits(m, copy, downweighted);
  if (downweighted > 0) result.flags |= fix_flag::kOutliers;
  if (!converged) result.flags |= fix_flag::kNotConverged;
  finish_result(anchors, copy.view(), o, result);
  if (result.ok()) {
    // Residual RMS over the measurements the fix kept, so a rejected outlier does not hide a good fit.
    models::LinearSystem sys;
    models::linearize(anchors, m, p, sys);
    double sum = 0.0;
    int n = 0, row = 0, bit = 0;
    auto add_rows = [&](int rows) {
      if (result.used & (uint64_t{1} << bit)) {
        sum += sys.residual.segment(row, rows).squaredNorm();
        n += rows;
      }
      row += rows;
      ++bit;
    };
    for_each_kind(copy, [&](const auto& list) {
      for (size_t i = 0; i < list.size(); ++i) add_rows(KindOf<decltype(list)>::kRows);
    });
    result.residual_rms = n > 0 ? std::sqrt(sum / n) : kNaN;
  } else {
    result.p = nan_vec3();
  }
  return result;
}

}  // namespace rtls
