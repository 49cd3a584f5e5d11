#include "rtls/engine/one_shot.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "rtls/models/kinds.hpp"
#include "rtls/solve/solvers.hpp"

namespace rtls::engine {

Fix make_fix(const Epoch& epoch, const SolveResult& result, Method method, const AnchorSet& anchors) {
  Fix fix;
  fix.t = epoch.t;
  fix.tag = epoch.tag;
  fix.p = result.p;
  fix.cov = result.cov;
  fix.method = method;
  fix.n_meas = std::popcount(result.used);
  fix.residual = result.residual_rms;
  fix.iterations = result.iterations;
  fix.flags = result.flags;
  std::vector<int> idx;
  models::for_each_anchor(
      epoch,
      [&](int i) {
        if (std::find(idx.begin(), idx.end(), i) == idx.end()) idx.push_back(i);
      },
      result.used);
  for (int i : idx) fix.anchors.push_back(anchors[i].id);
  return fix;
}

int OneShotStats::failures() const {
  int n = 0;
  for (int c : failures_by_status) n += c;
  return n;
}

std::string OneShotStats::summary() const {
  std::string s = fmt::format("{} fixes from {} epochs", fixes, epochs);
  if (failures() == 0) return s;
  s += fmt::format("; {} not solved:", failures());
  for (size_t i = 0; i < failures_by_status.size(); ++i)
    if (failures_by_status[i] > 0)
      s += fmt::format(" {} {}", failures_by_status[i], status_name(static_cast<SolveStatus>(i)));
  return s;
}

void solve_epoch(const Epoch& e, const AnchorSet& anchors, Method method, const SolveOptions& options,
                 OneShotStats& stats, const std::function<void(const Fix&)>& on_fix,
                 const std::function<void(const SolveFailure&)>& on_failure) {
  ++stats.epochs;
  const SolveResult r = solve(method, anchors, e.view(), options);
  if (r.ok()) {
    ++stats.fixes;
    if (on_fix) on_fix(make_fix(e, r, method, anchors));
    return;
  }
  ++stats.failures_by_status[static_cast<size_t>(r.status)];
  if (on_failure) {
    SolveFailure f{e.t, e.tag, r.status, r.message};
    if (r.status == SolveStatus::kDegenerateGeometry && r.weak_direction.norm() > 0.5)
      f.message += fmt::format(" (unobservable direction {:.3f} {:.3f} {:.3f})", r.weak_direction.x(),
                               r.weak_direction.y(), r.weak_direction.z());
    on_failure(f);
  }
}

OneShotStats solve_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors, Method method,
                          const SolveOptions& options, const std::function<void(const Fix&)>& on_fix,
                          const std::function<void(const SolveFailure&)>& on_failure) {
  OneShotStats stats;
  for (const Epoch& e : epochs) solve_epoch(e, anchors, method, options, stats, on_fix, on_failure);
  return stats;
}

}  // namespace rtls::engine
