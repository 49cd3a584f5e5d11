#include "calib/layout_search.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

#include "calib/gauge_frame.hpp"
#include "rtls/calib/mds.hpp"

namespace rtls::calib::detail {

std::vector<PairEdges> pairs_of(const RangeGraph& g) {
  std::map<std::pair<int, int>, size_t> index;
  std::vector<PairEdges> out;
  for (size_t k = 0; k < g.edges.size(); ++k) {
    const RangeEdge& e = g.edges[k];
    const auto [lo, hi] = std::minmax(e.i, e.j);
    const auto [it, added] = index.try_emplace({lo, hi}, out.size());
    if (added) out.push_back({lo, hi, {}, 0.0});
    out[it->second].edges.push_back(static_cast<int>(k));
  }
  for (PairEdges& p : out) {
    double w = 0;
    for (const int k : p.edges)
      w += 1.0 / (g.edges[static_cast<size_t>(k)].sigma * g.edges[static_cast<size_t>(k)].sigma);
    p.sigma = 1.0 / std::sqrt(w);
  }
  return out;
}

double pair_residual(const Problem& p, const PairEdges& pair) {
  double num = 0, den = 0;
  for (const int k : pair.edges) {
    const RangeEdge& e = p.g.edges[static_cast<size_t>(k)];
    num += edge_residual(p, e) / (e.sigma * e.sigma);
    den += 1.0 / (e.sigma * e.sigma);
  }
  return num / den;
}

std::vector<bool> excluded_edges(const RangeGraph& g, const std::vector<PairEdges>& pairs,
                                 const std::vector<bool>& pair_out, const std::vector<double>& u) {
  std::vector<bool> excluded(g.edges.size(), false);
  std::vector<size_t> order;
  for (size_t p = 0; p < pairs.size(); ++p)
    if (pair_out[p]) order.push_back(p);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return std::abs(u[a]) > std::abs(u[b]); });
  // At most half the pairs' redundancy (pairs beyond the 3n − 6 a layout needs) are left out.
  const int redundancy = static_cast<int>(pairs.size()) - (3 * g.size() - 6);
  int budget = std::max(0, redundancy / 2);
  for (const size_t p : order) {
    if (budget == 0) break;
    std::vector<bool> trial = excluded;
    for (const int k : pairs[p].edges) trial[static_cast<size_t>(k)] = true;
    const std::vector<int> deg = g.degrees(trial);
    if (std::any_of(deg.begin(), deg.end(), [](int d) { return d < 3; })) continue;
    excluded = std::move(trial);
    --budget;
  }
  return excluded;
}

namespace {

// One edge per pair: the inverse-variance weighted mean range with the σ of the mean. The search fits
// this graph (five repeats of a pair are one residual, not five) and the final fit uses every range.
RangeGraph pair_graph(const RangeGraph& g, const std::vector<PairEdges>& pairs) {
  RangeGraph pg;
  pg.ids = g.ids;
  for (size_t q = 0; q < pairs.size(); ++q) {
    double num = 0, den = 0;
    for (const int k : pairs[q].edges) {
      const RangeEdge& e = g.edges[static_cast<size_t>(k)];
      num += e.range / (e.sigma * e.sigma);
      den += 1.0 / (e.sigma * e.sigma);
    }
    pg.edges.push_back({pairs[q].i, pairs[q].j, num / den, pairs[q].sigma, static_cast<int>(q)});
  }
  return pg;
}

Eigen::MatrixX3d as_matrix(const std::vector<std::array<double, 3>>& x) {
  Eigen::MatrixX3d m(static_cast<Eigen::Index>(x.size()), 3);
  for (size_t i = 0; i < x.size(); ++i) m.row(static_cast<Eigen::Index>(i)) << x[i][0], x[i][1], x[i][2];
  return m;
}

// Inverse-variance weighted mean residual of each pair over its σ.
std::vector<double> pair_u(const Problem& p, const std::vector<PairEdges>& pairs) {
  std::vector<double> u(pairs.size());
  for (size_t q = 0; q < pairs.size(); ++q) {
    u[q] = pair_residual(p, pairs[q]) / pairs[q].sigma;
  }
  return u;
}

bool disagrees(double u, double threshold, bool one_sided) {
  return one_sided ? u > threshold : std::abs(u) > threshold;
}

// How far the pairs of a layout scatter, in σ: 1.4826 · median |u| (at least 1).
double residual_scale(const LayoutCandidate& c) {
  std::vector<double> a;
  for (const double u : c.u) a.push_back(std::abs(u));
  if (a.empty()) return 1.0;
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2), a.end());
  return std::max(1.0, 1.4826 * a[a.size() / 2]);
}

// Pair residuals, outliers (beyond the threshold times `scale`) and the score of the current layout.
void classify(const Problem& p, const std::vector<PairEdges>& pairs, double scale, LayoutCandidate& c) {
  c.u = pair_u(p, pairs);
  c.outlier.assign(pairs.size(), false);
  const double cap = p.o.outlier_threshold * p.o.outlier_threshold;
  c.score = 0;
  for (size_t q = 0; q < pairs.size(); ++q) {
    c.outlier[q] = disagrees(c.u[q], scale * p.o.outlier_threshold, p.o.one_sided);
    c.score += std::min(c.u[q] * c.u[q], cap);
  }
}

// From `start`: (a rough start: a robust fit first, to come near a layout at all) then trimmed least
// squares — the pairs that disagree beyond the threshold (times the layout's own residual scale, so a
// start still far off keeps most pairs) are left out and the rest fitted, until the set settles. A
// robust loss alone would not do: from a start with a blocked pair's anchor put right, its pull
// brings the anchor back to the compromise it came from.
bool fit_from(const Problem& proto, const Eigen::MatrixX3d& start, bool rough, const GaugeAnchors& ga,
              const std::vector<PairEdges>& pairs, GaugeKind& kind, std::string& gauge_text,
              LayoutCandidate& out) {
  Problem p{proto.g, proto.o, proto.prior, {}, {}, {}};
  if (!setup(p, start, ga.origin, ga.x_axis, ga.plane, kind, gauge_text).empty()) return false;
  if (rough) {
    if (!solve_once(p, std::vector<bool>(p.g.edges.size(), false), true)) return false;
    unmirror(p, kind, ga.plane);
  }
  std::vector<bool> previous;
  for (int it = 0; it < 6; ++it) {
    classify(p, pairs, 1.0, out);
    classify(p, pairs, residual_scale(out), out);
    std::vector<bool> excluded = excluded_edges(p.g, pairs, out.outlier, out.u);
    if (excluded == previous) break;
    if (!solve_once(p, excluded, false)) return false;
    unmirror(p, kind, ga.plane);
    previous = std::move(excluded);
  }
  classify(p, pairs, 1.0, out);
  out.x = p.x;
  out.b = p.b;
  return true;
}

// Anchor i reflected through the least-squares plane of its partners; false when the partners are
// (nearly) collinear or the anchor lies in their plane (the reflection would change nothing).
bool reflected_start(const LayoutCandidate& c, const std::vector<PairEdges>& pairs, int i,
                     Eigen::MatrixX3d& start) {
  std::vector<Vec3> partners;
  for (const PairEdges& p : pairs)
    if (p.i == i || p.j == i) {
      const auto& x = c.x[static_cast<size_t>(p.i == i ? p.j : p.i)];
      partners.emplace_back(x[0], x[1], x[2]);
    }
  if (partners.size() < 3) return false;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : partners) mean += v / static_cast<double>(partners.size());
  Eigen::MatrixX3d d(static_cast<Eigen::Index>(partners.size()), 3);
  for (size_t k = 0; k < partners.size(); ++k)
    d.row(static_cast<Eigen::Index>(k)) = (partners[k] - mean).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixX3d> svd(d, Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-3 * s(0))) return false;
  const Vec3 n = svd.matrixV().col(2);
  const auto& xi = c.x[static_cast<size_t>(i)];
  const Vec3 a(xi[0], xi[1], xi[2]);
  const double h = (a - mean).dot(n);
  if (std::abs(h) < 1e-3) return false;
  start = as_matrix(c.x);
  start.row(i) = (a - 2.0 * h * n).transpose();
  return true;
}

// Gauss-Newton on |p − x_j| = m_j over the partners in `use`, from p.
Vec3 trilaterate(const std::vector<Vec3>& x, const std::vector<double>& m, const std::vector<int>& use,
                 Vec3 p) {
  for (int it = 0; it < 20; ++it) {
    Eigen::MatrixX3d j(static_cast<Eigen::Index>(use.size()), 3);
    Eigen::VectorXd r(static_cast<Eigen::Index>(use.size()));
    for (size_t k = 0; k < use.size(); ++k) {
      const Vec3 d = p - x[static_cast<size_t>(use[k])];
      const double n = std::max(d.norm(), 1e-9);
      j.row(static_cast<Eigen::Index>(k)) = (d / n).transpose();
      r(static_cast<Eigen::Index>(k)) = m[static_cast<size_t>(use[k])] - n;
    }
    const Vec3 step = j.colPivHouseholderQr().solve(r);
    if (!step.allFinite()) break;
    p += step;
    if (step.norm() < 1e-9) break;
  }
  return p;
}

// Anchor i placed anew from its partners in the seed layout by consensus: every 4 partners give a
// position (linearised spheres, then Gauss-Newton), scored by how many partners agree. A blocked pair
// drags its anchor away from the others in the seed; this puts it back. The best few distinct positions
// are all returned: when two explanations (say two blocked pairs, or one other) are close in score, both
// must be fitted for the search to see that the data cannot tell them apart.
std::vector<Eigen::MatrixX3d> reseated_starts(const LayoutCandidate& c, const RangeGraph& pg, int i,
                                              double threshold_scale, double distinct, int keep) {
  std::vector<Vec3> x;
  std::vector<double> m, tol;
  for (const RangeEdge& e : pg.edges) {
    if (e.i != i && e.j != i) continue;
    const auto& xo = c.x[static_cast<size_t>(e.i == i ? e.j : e.i)];
    x.emplace_back(xo[0], xo[1], xo[2]);
    m.push_back(e.range);
    tol.push_back(threshold_scale * e.sigma);
  }
  const int k = static_cast<int>(x.size());
  if (k < 5) return {};  // four partners fit any position exactly: nothing to vote on
  auto at = [](const auto& v, int q) { return v[static_cast<size_t>(q)]; };
  std::vector<std::pair<double, Vec3>> hyp;
  std::vector<int> sub(4);
  const int n = std::min(k, 15);  // every 4-subset of up to 15 partners (1365)
  for (sub[0] = 0; sub[0] < n; ++sub[0])
    for (sub[1] = sub[0] + 1; sub[1] < n; ++sub[1])
      for (sub[2] = sub[1] + 1; sub[2] < n; ++sub[2])
        for (sub[3] = sub[2] + 1; sub[3] < n; ++sub[3]) {
          Eigen::Matrix3d a;
          Vec3 b;
          const Vec3& x0 = at(x, sub[0]);
          for (int r = 1; r < 4; ++r) {
            const int q = at(sub, r);
            a.row(r - 1) = 2.0 * (at(x, q) - x0).transpose();
            b(r - 1) = at(x, q).squaredNorm() - x0.squaredNorm() - at(m, q) * at(m, q) +
                       at(m, sub[0]) * at(m, sub[0]);
          }
          const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
          if (lu.rank() < 3) continue;
          const Vec3 p = trilaterate(x, m, sub, lu.solve(b));
          if (!p.allFinite()) continue;
          double cost = 0;
          for (int q = 0; q < k; ++q) {
            const double r = (at(m, q) - (p - at(x, q)).norm()) / at(tol, q);
            cost += std::min(r * r, 1.0);
          }
          hyp.emplace_back(cost, p);
        }
  std::sort(hyp.begin(), hyp.end(), [](const auto& u, const auto& v) { return u.first < v.first; });
  std::vector<Eigen::MatrixX3d> out;
  std::vector<Vec3> chosen;
  for (const auto& [cost, p0] : hyp) {
    if (static_cast<int>(chosen.size()) >= keep) break;
    std::vector<int> agree;
    for (int q = 0; q < k; ++q)
      if (std::abs(at(m, q) - (p0 - at(x, q)).norm()) <= at(tol, q)) agree.push_back(q);
    const Vec3 p = agree.size() >= 4 ? trilaterate(x, m, agree, p0) : p0;
    if (std::any_of(chosen.begin(), chosen.end(), [&](const Vec3& v) { return (v - p).norm() <= distinct; }))
      continue;
    chosen.push_back(p);
    Eigen::MatrixX3d start = as_matrix(c.x);
    start.row(i) = p.transpose();
    out.push_back(std::move(start));
  }
  return out;
}

}  // namespace

double layout_difference(const std::vector<std::array<double, 3>>& a,
                         const std::vector<std::array<double, 3>>& b, double tolerance,
                         std::vector<Vec3>* shifts) {
  const Eigen::MatrixX3d mb = as_matrix(b);
  std::vector<int> agree(a.size());
  std::iota(agree.begin(), agree.end(), 0);
  Eigen::MatrixX3d aligned;
  double worst = 0;
  // Align on every anchor, then again on the anchors that agree, so that one moved anchor does not tilt
  // the alignment of the others.
  for (int pass = 0; pass < 2; ++pass) {
    aligned = as_matrix(a);
    std::vector<Vec3> dst;
    for (const int i : agree) dst.push_back(mb.row(i).transpose());
    align_to_points(aligned, agree, dst);
    std::vector<int> next;
    worst = 0;
    for (Eigen::Index i = 0; i < mb.rows(); ++i) {
      const double d = (mb.row(i) - aligned.row(i)).norm();
      worst = std::max(worst, d);
      if (d <= tolerance) next.push_back(static_cast<int>(i));
    }
    if (next.size() < 4 || next.size() == agree.size()) break;
    agree = next;
  }
  if (shifts != nullptr) {
    shifts->clear();
    for (Eigen::Index i = 0; i < mb.rows(); ++i) shifts->push_back((mb.row(i) - aligned.row(i)).transpose());
  }
  return worst;
}

std::string search_layouts(const Problem& proto, const GaugeAnchors& gauge, GaugeKind& kind,
                           std::string& gauge_text, LayoutSearch& out) {
  const CalibrationOptions& o = proto.o;
  out.pairs = pairs_of(proto.g);
  const RangeGraph g = pair_graph(proto.g, out.pairs);
  const std::vector<PairEdges> unit = pairs_of(g);  // one edge each, in the order of out.pairs
  const Problem pp{g, o, proto.prior, {}, {}, {}};
  std::vector<LayoutCandidate> found;
  auto try_start = [&](const Eigen::MatrixX3d& start, int id) {
    LayoutCandidate c;
    ++out.starts;
    if (!fit_from(pp, start, id < 1000, gauge, unit, kind, gauge_text, c)) return;
    c.start = id;
    found.push_back(std::move(c));
  };
  const MdsResult all = mds_initialise(g);
  if (!all.ok) return all.message;
  try_start(all.x, 0);
  if (found.empty()) {
    // The gauge itself may be what fails: its message is the one to give.
    Problem p{g, o, proto.prior, {}, {}, {}};
    const std::string err = setup(p, all.x, gauge.origin, gauge.x_axis, gauge.plane, kind, gauge_text);
    return err.empty() ? "the robust least-squares pass failed" : err;
  }
  // MDS without one pair, for the pairs that disagree most with the first fit.
  std::vector<size_t> order(out.pairs.size());
  std::iota(order.begin(), order.end(), size_t{0});
  const std::vector<double> u0 = found.front().u;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return std::abs(u0[a]) > std::abs(u0[b]); });
  const int drops = std::min<int>(static_cast<int>(order.size()), std::max(0, o.search_starts));
  for (int k = 0; k < drops; ++k) {
    std::vector<bool> excluded(g.edges.size(), false);
    excluded[order[static_cast<size_t>(k)]] = true;
    const MdsResult m = mds_initialise(g, excluded);
    if (m.ok) try_start(m.x, 1 + k);
  }
  // Two blocked pairs bend the MDS together: without each two of the six that disagree most.
  const int top = std::min(drops, 6);
  for (int k = 0; k < top; ++k)
    for (int l = k + 1; l < top; ++l) {
      std::vector<bool> excluded(g.edges.size(), false);
      excluded[order[static_cast<size_t>(k)]] = excluded[order[static_cast<size_t>(l)]] = true;
      const MdsResult m = mds_initialise(g, excluded);
      if (m.ok) try_start(m.x, 100 + 10 * k + l);
    }
  // Ties (scores equal to rounding) keep the earlier start: the MDS of all pairs first, so that data
  // that cannot choose give the same answer as a single fit would.
  auto best_of = [&] {
    size_t best = 0;
    for (size_t k = 1; k < found.size(); ++k)
      if (found[k].score < found[best].score - 1e-3 * (1.0 + found[best].score)) best = k;
    return best;
  };
  // Each anchor of the best layout reflected through its partners' plane, and placed anew by its
  // partners' consensus (two rounds: a better layout found so gets its own).
  for (int round = 0; round < 2; ++round) {
    const LayoutCandidate seed = found[best_of()];
    const double scale = o.outlier_threshold * residual_scale(seed);
    for (int i = 0; i < g.size(); ++i) {
      Eigen::MatrixX3d start;
      if (reflected_start(seed, unit, i, start)) try_start(start, 1000 + i);
      for (const Eigen::MatrixX3d& r : reseated_starts(seed, g, i, scale, o.ambiguity_tolerance, 3))
        try_start(r, 2000 + i);
    }
    if (found[best_of()].score >= seed.score - 1e-3 * (1.0 + seed.score)) break;
  }
  out.best = found[best_of()];
  for (const LayoutCandidate& c : found) {
    if (c.score > out.best.score + o.ambiguity_margin) continue;
    if (layout_difference(c.x, out.best.x, o.ambiguity_tolerance) <= o.ambiguity_tolerance) continue;
    const bool seen =
        std::any_of(out.alternatives.begin(), out.alternatives.end(), [&](const LayoutCandidate& a) {
          return layout_difference(c.x, a.x, o.ambiguity_tolerance) <= o.ambiguity_tolerance;
        });
    if (!seen) out.alternatives.push_back(c);
  }
  std::sort(out.alternatives.begin(), out.alternatives.end(),
            [](const LayoutCandidate& a, const LayoutCandidate& b) { return a.score < b.score; });
  return {};
}

}  // namespace rtls::calib::detail
