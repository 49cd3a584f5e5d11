#include "rtls/calib/anchor_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "calib/calibration_problem.hpp"
#include "calib/layout_search.hpp"
#include "rtls/calib/mds.hpp"
#include "rtls/calib/range_graph.hpp"
#include "rtls/core/constants.hpp"

namespace rtls::calib {
namespace {

using detail::edge_residual;
using detail::edge_row;
using detail::GaugeAnchors;
using detail::linearise;
using detail::Linearised;
using detail::pos;
using detail::Problem;
using detail::setup;
using detail::solve_once;
using detail::unmirror;

// Moves the coordinate that dominates the least observable direction by a quarter of the mean range
// (up on the first restart, down on the second); false when that direction is an antenna delay.
bool move_off_saddle(Problem& p, const Eigen::VectorXd& v, int attempt) {
  Eigen::Index best = 0;
  v.cwiseAbs().maxCoeff(&best);
  double mean_range = 0;
  for (const RangeEdge& e : p.g.edges) mean_range += e.range / static_cast<double>(p.g.edges.size());
  for (int i = 0; i < p.g.size(); ++i)
    for (int q = 0; q < 3; ++q)
      if (p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(q)] == best) {
        p.x[static_cast<size_t>(i)][static_cast<size_t>(q)] += (attempt == 0 ? 0.25 : -0.5) * mean_range;
        return true;
      }
  return false;
}

// Names the anchor that dominates the least observable direction.
std::string weak_anchor(const Problem& p, const Eigen::VectorXd& v) {
  Eigen::Index best = 0;
  v.cwiseAbs().maxCoeff(&best);
  for (int i = 0; i < p.g.size(); ++i) {
    for (int q = 0; q < 3; ++q)
      if (p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(q)] == best)
        return fmt::format("the position of anchor '{}' ({}) is not determined by these ranges",
                           p.g.ids[static_cast<size_t>(i)], "xyz"[q]);
    if (p.layout.delay_col[static_cast<size_t>(i)] == best)
      return fmt::format(
          "the antenna delay of anchor '{}' is not observable from this range set (more pairs needed)",
          p.g.ids[static_cast<size_t>(i)]);
  }
  return "the anchor geometry is not determined by these ranges";
}

}  // namespace

AnchorSet CalibrationResult::anchor_set() const {
  std::vector<Anchor> out;
  for (const auto& a : anchors) out.push_back({a.id, a.position, a.delay / kSpeedOfLightVacuum});
  return AnchorSet(std::move(out));
}

const CalibratedAnchor* CalibrationResult::find(std::string_view id) const {
  for (const auto& a : anchors)
    if (a.id == id) return &a;
  return nullptr;
}

namespace {

// The gauge anchors' indices (origin, x axis, plane), or a message.
std::string pick_gauge(const RangeGraph& g, const CalibrationOptions& o, GaugeAnchors& out) {
  for (const std::string* id : {&o.origin, &o.x_axis, &o.plane})
    if (!id->empty() && !g.index(*id)) return fmt::format("gauge anchor '{}' has no ranges", *id);
  // Named anchors first; each one left open is the first anchor (in file order) not named already.
  const int none = -1;
  out.origin = o.origin.empty() ? none : *g.index(o.origin);
  out.x_axis = o.x_axis.empty() ? none : *g.index(o.x_axis);
  out.plane = o.plane.empty() ? none : *g.index(o.plane);
  for (int* role : {&out.origin, &out.x_axis, &out.plane}) {
    if (*role != none) continue;
    int k = 0;
    while (k == out.origin || k == out.x_axis || k == out.plane) ++k;
    *role = k;
  }
  if (out.origin == out.x_axis || out.origin == out.plane || out.x_axis == out.plane)
    return "origin, x-axis and plane anchors must be three different anchors";
  return {};
}

// Input checks that need no solve: valid ranges, enough anchors, priors on known anchors, degree ≥ 3.
std::string check_problem(std::span<const InterAnchorRange> ranges, const RangeGraph& g) {
  for (size_t k = 0; k < ranges.size(); ++k) {
    const auto& r = ranges[k];
    if (!(std::isfinite(r.range) && r.range >= 0) || r.a == r.b || !(r.sigma >= 0))
      return fmt::format("range {} ({}–{}) is invalid: {}", k + 1, r.a, r.b, r.range);
  }
  const int n = g.size();
  if (n < 4) return fmt::format("need ranges between at least four anchors, got {}", n);
  return {};
}

std::string attach_priors(const RangeGraph& g, const CalibrationOptions& o, Problem& p) {
  for (const AnchorPrior& a : o.priors) {
    const auto i = g.index(a.id);
    if (!i) return fmt::format("prior for anchor '{}', which has no ranges", a.id);
    p.prior[static_cast<size_t>(*i)] = &a;
  }
  const std::vector<int> deg = g.degrees();
  for (int i = 0; i < g.size(); ++i)
    if (deg[static_cast<size_t>(i)] < 3)
      return fmt::format("anchor '{}' has ranges to only {} other anchor(s); 3 are needed in 3D",
                         g.ids[static_cast<size_t>(i)], deg[static_cast<size_t>(i)]);
  return {};
}

// The state of data snooping: the final fit, its covariance and the statistics of every range.
struct Snooping {
  std::vector<bool> excluded;
  Linearised lin;
  Eigen::MatrixXd cov;
  std::vector<double> redundancy, wstd;
};

// Plain least squares, then the range with the largest standardised residual w above the threshold is
// excluded (never one that would leave an anchor with fewer than 3 ranges) and the fit repeated.
std::string snoop(Problem& p, GaugeKind kind, int plane, Snooping& s) {
  const RangeGraph& g = p.g;
  const CalibrationOptions& o = p.o;
  const int max_reject = o.max_rejections >= 0
                             ? o.max_rejections
                             : std::max(0, (static_cast<int>(g.edges.size()) - p.layout.columns) / 2);
  s.redundancy.assign(g.edges.size(), kNaN);
  s.wstd.assign(g.edges.size(), kNaN);
  int restarts = 0;
  for (int rejected = 0;;) {
    if (!solve_once(p, s.excluded, false)) return "the least-squares solve failed";
    unmirror(p, kind, plane);
    s.lin = linearise(p, s.excluded);
    const Eigen::MatrixXd normal = s.lin.j.transpose() * s.lin.j;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(normal);
    const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
    if (!(lmin > lmax * 1e-12)) {
      // The fit can stop on a saddle where an anchor lies in the plane of its neighbours (no range has a
      // gradient across it); a determined geometry leaves it from a start moved off that plane.
      if (restarts < 2 && move_off_saddle(p, es.eigenvectors().col(0), restarts)) {
        ++restarts;
        continue;
      }
      return weak_anchor(p, es.eigenvectors().col(0));
    }
    s.cov = es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    std::fill(s.redundancy.begin(), s.redundancy.end(), kNaN);
    std::fill(s.wstd.begin(), s.wstd.end(), kNaN);
    int worst = -1;
    double worst_w = 0;
    for (Eigen::Index row = 0; row < s.lin.j.rows(); ++row) {
      const int e = s.lin.row_edge[static_cast<size_t>(row)];
      if (e < 0) continue;
      const double r = 1.0 - s.lin.j.row(row).dot(s.cov * s.lin.j.row(row).transpose());
      s.redundancy[static_cast<size_t>(e)] = std::clamp(r, 0.0, 1.0);
      if (r < o.min_redundancy) continue;
      const double w = s.lin.r(row) / std::sqrt(r);
      s.wstd[static_cast<size_t>(e)] = w;
      const double test = o.one_sided ? w : std::abs(w);
      if (test > worst_w) {
        worst_w = test;
        worst = e;
      }
    }
    if (worst < 0 || worst_w <= o.outlier_threshold || rejected >= max_reject) return {};
    std::vector<bool> trial = s.excluded;
    trial[static_cast<size_t>(worst)] = true;
    const std::vector<int> d2 = g.degrees(trial);
    if (std::any_of(d2.begin(), d2.end(), [](int d) { return d < 3; })) return {};  // never lose an anchor
    s.excluded = trial;
    ++rejected;
  }
}

// Residuals, redundancies and standardised residuals of every range, the fit's statistics and the
// anchors with their covariance and delays.
void report(const Problem& p, const Snooping& s, CalibrationResult& res) {
  const RangeGraph& g = p.g;
  double ss = 0;
  int used = 0;
  for (size_t k = 0; k < g.edges.size(); ++k) {
    const RangeEdge& e = g.edges[k];
    RangeCheck& rc = res.ranges[static_cast<size_t>(e.source)];
    rc.residual = edge_residual(p, e);
    rc.redundancy = s.redundancy[k];
    rc.standardised = s.wstd[k];
    rc.flagged = s.excluded[k];
    if (s.excluded[k]) {
      // Tested against the solution without it: its standardised residual is e / (σ·√(1 + jᵀ C j)).
      Eigen::RowVectorXd row = edge_row(p, e, p.layout.columns) / e.sigma;
      if (p.o.estimate_delays) {  // the position columns only (the delays' share is left out, as before)
        row(p.layout.delay_col[static_cast<size_t>(e.i)]) = 0;
        row(p.layout.delay_col[static_cast<size_t>(e.j)]) = 0;
      }
      rc.standardised = rc.residual / e.sigma / std::sqrt(1.0 + row.dot(s.cov * row.transpose()));
      ++res.flagged;
    } else {
      ss += rc.residual * rc.residual;
      ++used;
    }
  }
  res.rms_residual = used > 0 ? std::sqrt(ss / used) : kNaN;
  res.chi2 = s.lin.r.squaredNorm();
  res.dof = static_cast<int>(s.lin.j.rows()) - p.layout.columns;
  for (int i = 0; i < g.size(); ++i) {
    CalibratedAnchor a;
    a.id = g.ids[static_cast<size_t>(i)];
    a.position = pos(p, i);
    a.cov = Mat3::Zero();
    for (int q = 0; q < 3; ++q)
      for (int t = 0; t < 3; ++t) {
        const int cq = p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(q)];
        const int ct = p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(t)];
        if (cq >= 0 && ct >= 0) a.cov(q, t) = s.cov(cq, ct);
      }
    a.delay = p.b[static_cast<size_t>(i)];
    if (const int cd = p.layout.delay_col[static_cast<size_t>(i)]; cd >= 0)
      a.delay_sigma = std::sqrt(s.cov(cd, cd));
    res.anchors.push_back(a);
  }
}

// Re-admits the excluded pairs whose mean residual the fit without them predicts within the threshold:
// w = r̄ / (σ̄ √(1 + jᵀ C j)), j the pair's whitened row. True when any came back.
bool readmit(const Problem& p, const std::vector<detail::PairEdges>& pairs, Snooping& s) {
  bool any = false;
  for (const detail::PairEdges& q : pairs) {
    if (!std::all_of(q.edges.begin(), q.edges.end(),
                     [&](int k) { return s.excluded[static_cast<size_t>(k)]; }))
      continue;
    const RangeEdge& e0 = p.g.edges[static_cast<size_t>(q.edges.front())];
    const Eigen::RowVectorXd row = edge_row(p, e0, p.layout.columns) / q.sigma;
    const double w =
        detail::pair_residual(p, q) / q.sigma / std::sqrt(1.0 + row.dot(s.cov * row.transpose()));
    if (p.o.one_sided ? w > p.o.outlier_threshold : std::abs(w) > p.o.outlier_threshold) continue;
    for (const int k : q.edges) s.excluded[static_cast<size_t>(k)] = false;
    any = true;
  }
  return any;
}

// The search's other layouts, aligned on the solution; the anchors that move get the move in their
// covariance.
void add_alternatives(const Problem& p, const detail::LayoutSearch& search, CalibrationResult& res) {
  for (const detail::LayoutCandidate& c : search.alternatives) {
    AlternativeLayout alt;
    std::vector<Vec3> shifts;
    alt.max_shift = detail::layout_difference(c.x, p.x, p.o.ambiguity_tolerance, &shifts);
    if (alt.max_shift <= p.o.ambiguity_tolerance) continue;  // the final fit moved onto it
    alt.score_difference = std::max(0.0, c.score - search.best.score);
    bool same_pairs = true;
    for (size_t q = 0; q < search.pairs.size(); ++q) {
      const auto& edges = search.pairs[q].edges;
      const bool left_out = std::all_of(edges.begin(), edges.end(), [&](int k) {
        return res.ranges[static_cast<size_t>(p.g.edges[static_cast<size_t>(k)].source)].flagged;
      });
      same_pairs = same_pairs && left_out == c.outlier[q];
    }
    for (int i = 0; i < p.g.size(); ++i) {
      CalibratedAnchor a;
      a.id = p.g.ids[static_cast<size_t>(i)];
      a.position = Vec3(c.x[static_cast<size_t>(i)][0], c.x[static_cast<size_t>(i)][1],
                        c.x[static_cast<size_t>(i)][2]);
      a.delay = c.b[static_cast<size_t>(i)];
      alt.anchors.push_back(a);
      // Moved: farther than the tolerance and, when the layout leaves other pairs out than the solution,
      // than 3σ of the solution's own covariance along the move (another outlier decision that slides a
      // weakly placed anchor within its σ is not a second answer; a second minimum with the same pairs is).
      const Vec3& d = shifts[static_cast<size_t>(i)];
      const Mat3& c0 = res.anchors[static_cast<size_t>(i)].cov;
      const double m2 = d.dot(c0.completeOrthogonalDecomposition().pseudoInverse() * d);
      if (d.norm() > p.o.ambiguity_tolerance && (same_pairs || !(m2 <= 9.0))) alt.moved.push_back(a.id);
    }
    if (alt.moved.empty()) continue;
    for (int i = 0; i < p.g.size(); ++i) {
      const Vec3& d = shifts[static_cast<size_t>(i)];
      if (std::find(alt.moved.begin(), alt.moved.end(), alt.anchors[static_cast<size_t>(i)].id) !=
          alt.moved.end())
        res.anchors[static_cast<size_t>(i)].cov += d * d.transpose();
    }
    for (size_t q = 0; q < search.pairs.size(); ++q)
      if (c.outlier[q])
        for (const int k : search.pairs[q].edges)
          alt.flagged.push_back(p.g.edges[static_cast<size_t>(k)].source);
    std::sort(alt.flagged.begin(), alt.flagged.end());
    res.alternatives.push_back(std::move(alt));
  }
  res.ambiguous = !res.alternatives.empty();
}
}  // namespace

CalibrationResult calibrate_anchors(std::span<const InterAnchorRange> ranges, const CalibrationOptions& o) {
  CalibrationResult res;
  std::vector<std::string> order;  // the origin first (when named), then the anchors in file order
  if (!o.origin.empty()) order.push_back(o.origin);
  const RangeGraph g = build_range_graph(ranges, o.default_sigma, order);
  res.ranges.resize(ranges.size());
  for (size_t k = 0; k < ranges.size(); ++k) res.ranges[k].source = static_cast<int>(k);
  Problem p{g, o, std::vector<const AnchorPrior*>(static_cast<size_t>(g.size()), nullptr), {}, {}, {}};
  GaugeAnchors gauge;
  res.message = check_problem(ranges, g);
  if (res.message.empty()) res.message = pick_gauge(g, o, gauge);
  if (res.message.empty()) res.message = attach_priors(g, o, p);
  if (!res.message.empty()) return res;
  const MdsResult start = mds_initialise(g);
  if (!start.ok) {
    res.message = start.message;
    return res;
  }
  res.message = setup(p, start.x, gauge.origin, gauge.x_axis, gauge.plane, res.gauge_kind, res.gauge);
  if (!res.message.empty()) return res;
  Snooping snooping;
  snooping.excluded.assign(g.edges.size(), false);
  detail::LayoutSearch search;
  if (o.search) {
    res.message = detail::search_layouts(p, gauge, res.gauge_kind, res.gauge, search);
    if (!res.message.empty()) return res;
    res.starts = search.starts;
    p.x = search.best.x;
    p.b = search.best.b;
    snooping.excluded = detail::excluded_edges(g, search.pairs, search.best.outlier, search.best.u);
  } else {
    // The robust pass only gives a start near the consistent solution (a bad start can converge to the
    // mirror image); data snooping then runs on the plain least-squares fit, whose w statistics are the
    // ones with a known distribution.
    res.starts = 1;
    if (!solve_once(p, snooping.excluded, true)) {
      res.message = "the robust least-squares pass failed";
      return res;
    }
    unmirror(p, res.gauge_kind, gauge.plane);
  }
  res.message = snoop(p, res.gauge_kind, gauge.plane, snooping);
  if (!res.message.empty()) return res;
  // A pair the search left out comes back when the final fit agrees with it.
  for (int round = 0; o.search && round < 3 && readmit(p, search.pairs, snooping); ++round) {
    res.message = snoop(p, res.gauge_kind, gauge.plane, snooping);
    if (!res.message.empty()) return res;
  }
  report(p, snooping, res);
  if (o.search) add_alternatives(p, search, res);
  res.ok = true;
  return res;
}

}  // namespace rtls::calib
