#include <cmath>

#include "iterative.hpp"
#include "rtls/models/kinds.hpp"
#include "rtls/solve/geometry.hpp"

namespace rtls {
namespace {

bool common_reference(const MeasurementView& m) {
  if (m.tdoas.empty()) return false;
  for (const auto& d : m.tdoas)
    if (d.anchor_a != m.tdoas.front().anchor_a) return false;
  return true;
}

Vec3 centroid_guess(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  Vec3 sum = Vec3::Zero();
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  int n = 0;
  auto add = [&](int i) {
    const Vec3& a = anchors.position(i);
    sum += a;
    lo = lo.cwiseMin(a);
    hi = hi.cwiseMax(a);
    ++n;
  };
  models::for_each_anchor(m, add);
  Vec3 c = n > 0 ? Vec3(sum / n) : Vec3::Zero();
  // On the plane of a planar layout the range Jacobian has no z component; start 1 m below it (anchors
  // are usually mounted above the tags). The mirror solution above stays reachable by a prior/initial.
  const Vec3 span = hi - lo;
  if (n > 0 && span.z() < 0.1 * std::max(span.x(), span.y())) c.z() -= 1.0;
  if (o.fixed_height) c.z() = *o.fixed_height;
  return c;
}

// A height measurement knows z better than a closed form of ranges from anchors near one plane does,
// and it picks the side of that plane: the start takes z from the heights (their 1/σ²-weighted mean).
void take_measured_height(const MeasurementView& m, const SolveOptions& o, Vec3& p) {
  if (m.heights.empty() || o.fixed_height) return;
  double sum = 0.0, weights = 0.0;
  for (const HeightMeas& h : m.heights) {
    const double s = models::sigma_of(h, o.noise);
    sum += h.z / (s * s);
    weights += 1.0 / (s * s);
  }
  if (weights > 0.0 && std::isfinite(sum / weights)) p.z() = sum / weights;
}

}  // namespace

Vec3 initial_guess(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  SolveOptions closed = o;
  closed.initial.reset();
  closed.position_only = true;
  const int need = o.fixed_height ? 3 : 4;
  Vec3 best = nan_vec3();
  double best_chi2 = std::numeric_limits<double>::infinity();
  int candidates = 0;
  auto consider = [&](const SolveResult& r) {
    if (!r.ok() || !r.p.allFinite()) return;
    ++candidates;
    const bool mixed = m.count() != static_cast<int>(m.ranges.size()) &&
                       m.count() != static_cast<int>(m.tdoas.size()) &&
                       m.count() != static_cast<int>(m.aoas.size());
    // One kind of measurement gives one candidate; only a mixed epoch needs them ranked.
    const double chi2 = mixed ? evaluate_point(anchors, m, r.p, o).chi2 : 0.0;
    if (chi2 < best_chi2 || !best.allFinite()) {
      best_chi2 = chi2;
      best = r.p;
    }
  };
  if (static_cast<int>(m.ranges.size()) >= need)
    consider(solve_ls(anchors, MeasurementView{m.ranges, {}, {}}, closed));
  // Four anchors give three differences: enough for the TDOA closed form (chan falls back to it).
  if (static_cast<int>(m.tdoas.size()) >= need - 1 && common_reference(m))
    consider(solve_chan(anchors, MeasurementView{{}, m.tdoas, {}}, closed));
  if (m.aoas.size() >= 2) consider(solve_aoa_ls(anchors, MeasurementView{{}, {}, m.aoas}, closed));
  if (candidates == 0) best = centroid_guess(anchors, m, o);
  take_measured_height(m, o, best);
  return best;
}

SolveResult solve(Method method, const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& o) {
  switch (method) {
    case Method::kTrilateration:
      return solve_trilateration(anchors, m, o);
    case Method::kLs:
      return solve_ls(anchors, m, o);
    case Method::kLsCentred:
      return solve_ls_centred(anchors, m, o);
    case Method::kWls:
      return solve_wls(anchors, m, o);
    case Method::kGn:
      return solve_gn(anchors, m, o);
    case Method::kLm:
      return solve_lm(anchors, m, o);
    case Method::kRobust:
      return solve_robust(anchors, m, o);
    case Method::kChan:
      return solve_chan(anchors, m, o);
    case Method::kTdoaClosed:
      return solve_tdoa_closed(anchors, m, o);
    case Method::kAoaMidpoint:
      return solve_aoa_midpoint(anchors, m, o);
    case Method::kAoaLs:
      return solve_aoa_ls(anchors, m, o);
    case Method::kHybrid:
      return solve_hybrid(anchors, m, o);
    case Method::kConsensus:
      return solve_consensus(anchors, m, o);
    case Method::kKf:
    case Method::kEkf:
    case Method::kUkf:
      return failed(SolveStatus::kUnsupported, "a tracking filter (rtls track), not a one-shot method");
  }
  SolveResult r;
  r.status = SolveStatus::kUnsupported;
  r.message = "unknown method";
  return r;
}

}  // namespace rtls
