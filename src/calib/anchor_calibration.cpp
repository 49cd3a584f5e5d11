#include "rtls/calib/anchor_calibration.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "calib/gauge_frame.hpp"
#include "rtls/calib/mds.hpp"
#include "rtls/calib/range_graph.hpp"
#include "rtls/core/constants.hpp"

namespace rtls::calib {
namespace {

struct RangeCost {
  double range, sigma;
  template <typename T>
  bool operator()(const T* a, const T* b, const T* da, const T* db, T* res) const {
    const T dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    // sqrt has an infinite derivative at 0; anchors never coincide, so a tiny floor only guards the start
    res[0] = (ceres::sqrt(dx * dx + dy * dy + dz * dz + T(1e-18)) + da[0] + db[0] - T(range)) / T(sigma);
    return true;
  }
};

struct PriorCost {
  Vec3 value;
  std::array<bool, 3> given;
  double sigma;
  template <typename T>
  bool operator()(const T* a, T* res) const {
    for (int k = 0; k < 3; ++k) res[k] = given[k] ? (a[k] - T(value[k])) / T(sigma) : T(0);
    return true;
  }
};

// Which coordinates are held and at what value; which are free parameters (column index).
struct Layout {
  std::vector<std::array<bool, 3>> fixed;
  std::vector<std::array<int, 3>> col;
  std::vector<int> delay_col;
  int columns = 0;
};

struct Problem {
  const RangeGraph& g;
  const CalibrationOptions& o;
  std::vector<const AnchorPrior*> prior;  // per anchor, nullptr if none
  std::vector<std::array<double, 3>> x;
  std::vector<double> b;
  Layout layout;
};

Vec3 pos(const Problem& p, int i) { return {p.x[i][0], p.x[i][1], p.x[i][2]}; }

bool given(const AnchorPrior* a, int k) {
  if (a == nullptr) return false;
  return std::isfinite(k == 0 ? a->x : (k == 1 ? a->y : a->z));
}
double prior_value(const AnchorPrior& a, int k) { return k == 0 ? a.x : (k == 1 ? a.y : a.z); }

// Gauge + start values. Returns an error message or "".
std::string setup(Problem& p, const Eigen::MatrixX3d& mds, int o, int ax, int pl, GaugeKind& kind,
                  std::string& gauge) {
  const int n = p.g.size();
  Eigen::MatrixX3d x = mds;
  p.layout.fixed.assign(static_cast<size_t>(n), {false, false, false});
  std::vector<int> full_idx, height_idx;
  std::vector<Vec3> full_dst;
  for (int i = 0; i < n; ++i) {
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    if (given(a, 0) && given(a, 1) && given(a, 2)) {
      full_idx.push_back(i);
      full_dst.emplace_back(a->x, a->y, a->z);
    }
    if (given(a, 2)) height_idx.push_back(i);
    for (int k = 0; k < 3; ++k)
      if (given(a, k) && a->sigma <= 0) p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)] = true;
  }
  if (full_idx.size() >= 3) {
    align_to_points(x, full_idx, full_dst);
    kind = GaugeKind::kKnownPoints;
    gauge = fmt::format("known points ({} anchors with x, y, z given)", full_idx.size());
  } else {
    for (int i = 0; i < n; ++i)
      if ((given(p.prior[static_cast<size_t>(i)], 0) || given(p.prior[static_cast<size_t>(i)], 1)))
        return fmt::format("anchor '{}': known x or y needs at least three anchors with x, y and z known",
                           p.g.ids[static_cast<size_t>(i)]);
    if (height_idx.empty()) {
      const Vec3 xo = x.row(o).transpose();
      const Vec3 up = (Vec3(x.row(ax).transpose()) - xo).cross(Vec3(x.row(pl).transpose()) - xo);
      if (up.norm() < 1e-9) return "the gauge anchors (origin, x-axis, plane) are collinear";
      to_frame(x, up.normalized(), 0.0, o, ax, pl);
      if (x.col(2).sum() < 0) x.col(2) *= -1.0;
      p.layout.fixed[static_cast<size_t>(o)] = {true, true, true};
      p.layout.fixed[static_cast<size_t>(ax)][1] = p.layout.fixed[static_cast<size_t>(ax)][2] = true;
      p.layout.fixed[static_cast<size_t>(pl)][2] = true;
      kind = GaugeKind::kFree;
      gauge = fmt::format("origin '{}', +X through '{}', XY plane through '{}' (y > 0), others on z >= 0",
                          p.g.ids[static_cast<size_t>(o)], p.g.ids[static_cast<size_t>(ax)],
                          p.g.ids[static_cast<size_t>(pl)]);
    } else {
      if (height_idx.size() < 3)
        return fmt::format("known heights need at least three anchors (got {})", height_idx.size());
      // Fit h_i = nᵀ x_i + c over the anchors of known height: n is the up direction of the MDS frame.
      Eigen::MatrixXd a(static_cast<Eigen::Index>(height_idx.size()), 4);
      Eigen::VectorXd h(a.rows());
      for (size_t k = 0; k < height_idx.size(); ++k) {
        a.row(static_cast<Eigen::Index>(k)) << x.row(height_idx[k]), 1.0;
        h(static_cast<Eigen::Index>(k)) = p.prior[static_cast<size_t>(height_idx[k])]->z;
      }
      const Eigen::Vector4d nc = a.colPivHouseholderQr().solve(h);
      const Vec3 nvec = nc.head<3>();
      if (!(nvec.norm() > 1e-6))
        return "the anchors of known height do not fix the vertical (their heights are all equal and they "
               "are collinear, or too few)";
      const double z_o = nvec.normalized().dot(Vec3(x.row(o).transpose())) + nc(3) / nvec.norm();
      to_frame(x, nvec.normalized(), z_o, o, ax, pl);
      p.layout.fixed[static_cast<size_t>(o)][0] = p.layout.fixed[static_cast<size_t>(o)][1] = true;
      p.layout.fixed[static_cast<size_t>(ax)][1] = true;
      kind = GaugeKind::kKnownHeights;
      gauge = fmt::format("origin '{}' at x = y = 0, +X through '{}', '{}' at y > 0, heights from {} anchors",
                          p.g.ids[static_cast<size_t>(o)], p.g.ids[static_cast<size_t>(ax)],
                          p.g.ids[static_cast<size_t>(pl)], height_idx.size());
    }
  }
  p.x.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) p.x[static_cast<size_t>(i)][static_cast<size_t>(k)] = x(i, k);
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k)
      if (given(a, k) && p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)])
        p.x[static_cast<size_t>(i)][static_cast<size_t>(k)] = prior_value(*a, k);
  }
  p.b.assign(static_cast<size_t>(n), 0.0);
  p.layout.col.assign(static_cast<size_t>(n), {-1, -1, -1});
  p.layout.delay_col.assign(static_cast<size_t>(n), -1);
  int c = 0;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      if (!p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)])
        p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(k)] = c++;
  if (p.o.estimate_delays)
    for (int i = 0; i < n; ++i) p.layout.delay_col[static_cast<size_t>(i)] = c++;
  p.layout.columns = c;
  return "";
}

bool solve_once(Problem& p, const std::vector<bool>& excluded, bool robust) {
  ceres::Problem problem;
  const int n = p.g.size();
  for (int i = 0; i < n; ++i) {
    problem.AddParameterBlock(p.x[static_cast<size_t>(i)].data(), 3);
    problem.AddParameterBlock(&p.b[static_cast<size_t>(i)], 1);
    if (!p.o.estimate_delays) problem.SetParameterBlockConstant(&p.b[static_cast<size_t>(i)]);
  }
  for (size_t k = 0; k < p.g.edges.size(); ++k) {
    if (excluded[k]) continue;
    const RangeEdge& e = p.g.edges[k];
    auto* cost = new ceres::AutoDiffCostFunction<RangeCost, 1, 3, 3, 1, 1>(new RangeCost{e.range, e.sigma});
    ceres::LossFunction* loss = robust ? new ceres::CauchyLoss(p.o.loss_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, p.x[static_cast<size_t>(e.i)].data(),
                             p.x[static_cast<size_t>(e.j)].data(), &p.b[static_cast<size_t>(e.i)],
                             &p.b[static_cast<size_t>(e.j)]);
  }
  for (int i = 0; i < n; ++i) {
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    if (a != nullptr && a->sigma > 0) {
      PriorCost pc{Vec3(a->x, a->y, a->z), {given(a, 0), given(a, 1), given(a, 2)}, a->sigma};
      for (int k = 0; k < 3; ++k)
        if (!pc.given[static_cast<size_t>(k)]) pc.value[k] = 0;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 3, 3>(new PriorCost(pc)), nullptr,
                               p.x[static_cast<size_t>(i)].data());
    }
    std::vector<int> constant;
    for (int k = 0; k < 3; ++k)
      if (p.layout.fixed[static_cast<size_t>(i)][static_cast<size_t>(k)]) constant.push_back(k);
    if (constant.size() == 3)
      problem.SetParameterBlockConstant(p.x[static_cast<size_t>(i)].data());
    else if (!constant.empty())
      problem.SetManifold(p.x[static_cast<size_t>(i)].data(), new ceres::SubsetManifold(3, constant));
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = p.o.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return summary.IsSolutionUsable();
}

// Whitened Jacobian of the used ranges (and soft priors) over the free parameters, and residuals.
struct Linearised {
  Eigen::MatrixXd j;
  Eigen::VectorXd r;
  std::vector<int> row_edge;  // edge index of each row, −1 for prior rows
};

Linearised linearise(const Problem& p, const std::vector<bool>& excluded) {
  Linearised l;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> res;
  const int c = p.layout.columns;
  for (size_t k = 0; k < p.g.edges.size(); ++k) {
    if (excluded[k]) continue;
    const RangeEdge& e = p.g.edges[k];
    const Vec3 d = pos(p, e.i) - pos(p, e.j);
    const double dist = d.norm();
    const Vec3 u = d / dist;
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(c);
    for (int q = 0; q < 3; ++q) {
      if (int ci = p.layout.col[static_cast<size_t>(e.i)][static_cast<size_t>(q)]; ci >= 0) row(ci) += u[q];
      if (int cj = p.layout.col[static_cast<size_t>(e.j)][static_cast<size_t>(q)]; cj >= 0) row(cj) -= u[q];
    }
    if (p.o.estimate_delays) {
      row(p.layout.delay_col[static_cast<size_t>(e.i)]) += 1;
      row(p.layout.delay_col[static_cast<size_t>(e.j)]) += 1;
    }
    rows.push_back(row / e.sigma);
    res.push_back((e.range - dist - p.b[static_cast<size_t>(e.i)] - p.b[static_cast<size_t>(e.j)]) / e.sigma);
    l.row_edge.push_back(static_cast<int>(k));
  }
  for (int i = 0; i < p.g.size(); ++i) {
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    if (a == nullptr || a->sigma <= 0) continue;
    for (int q = 0; q < 3; ++q) {
      const int ci = p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(q)];
      if (!given(a, q) || ci < 0) continue;
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(c);
      row(ci) = 1.0 / a->sigma;
      rows.push_back(row);
      res.push_back((prior_value(*a, q) - p.x[static_cast<size_t>(i)][static_cast<size_t>(q)]) / a->sigma);
      l.row_edge.push_back(-1);
    }
  }
  l.j.resize(static_cast<Eigen::Index>(rows.size()), c);
  l.r.resize(static_cast<Eigen::Index>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    l.j.row(static_cast<Eigen::Index>(k)) = rows[k];
    l.r(static_cast<Eigen::Index>(k)) = res[k];
  }
  return l;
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

CalibrationResult calibrate_anchors(std::span<const InterAnchorRange> ranges, const CalibrationOptions& o) {
  CalibrationResult res;
  std::vector<std::string> order;
  for (const std::string* id : {&o.origin, &o.x_axis, &o.plane})
    if (!id->empty()) order.push_back(*id);
  const RangeGraph g = build_range_graph(ranges, o.default_sigma, order);
  const int n = g.size();
  res.ranges.resize(ranges.size());
  for (size_t k = 0; k < ranges.size(); ++k) res.ranges[k].source = static_cast<int>(k);
  for (size_t k = 0; k < ranges.size(); ++k) {
    const auto& r = ranges[k];
    if (!(std::isfinite(r.range) && r.range >= 0) || r.a == r.b || !(r.sigma >= 0)) {
      res.message = fmt::format("range {} ({}–{}) is invalid: {}", k + 1, r.a, r.b, r.range);
      return res;
    }
  }
  if (n < 4) {
    res.message = fmt::format("need ranges between at least four anchors, got {}", n);
    return res;
  }
  for (const std::string* id : {&o.origin, &o.x_axis, &o.plane})
    if (!id->empty() && !g.index(*id)) {
      res.message = fmt::format("gauge anchor '{}' has no ranges", *id);
      return res;
    }
  const int io = o.origin.empty() ? 0 : *g.index(o.origin);
  const int ix = o.x_axis.empty() ? (io == 1 ? 0 : 1) : *g.index(o.x_axis);
  int ip = 2;
  if (!o.plane.empty()) {
    ip = *g.index(o.plane);
  } else {
    while (ip == io || ip == ix) ++ip;
  }
  if (io == ix || io == ip || ix == ip) {
    res.message = "origin, x-axis and plane anchors must be three different anchors";
    return res;
  }
  Problem p{g, o, std::vector<const AnchorPrior*>(static_cast<size_t>(n), nullptr), {}, {}, {}};
  for (const AnchorPrior& a : o.priors) {
    const auto i = g.index(a.id);
    if (!i) {
      res.message = fmt::format("prior for anchor '{}', which has no ranges", a.id);
      return res;
    }
    p.prior[static_cast<size_t>(*i)] = &a;
  }
  const std::vector<int> deg = g.degrees();
  for (int i = 0; i < n; ++i)
    if (deg[static_cast<size_t>(i)] < 3) {
      res.message = fmt::format("anchor '{}' has ranges to only {} other anchor(s); 3 are needed in 3D",
                                g.ids[static_cast<size_t>(i)], deg[static_cast<size_t>(i)]);
      return res;
    }
  const MdsResult start = mds_initialise(g);
  if (!start.ok) {
    res.message = start.message;
    return res;
  }
  if (std::string err = setup(p, start.x, io, ix, ip, res.gauge_kind, res.gauge); !err.empty()) {
    res.message = err;
    return res;
  }
  std::vector<bool> excluded(g.edges.size(), false);
  const int max_reject = o.max_rejections >= 0
                             ? o.max_rejections
                             : std::max(0, (static_cast<int>(g.edges.size()) - p.layout.columns) / 2);
  Linearised lin;
  Eigen::MatrixXd cov;
  std::vector<double> redundancy(g.edges.size(), kNaN), wstd(g.edges.size(), kNaN);
  // The robust pass only gives a start near the consistent solution; data snooping then runs on the
  // plain least-squares fit, whose w statistics are the ones with a known distribution.
  if (!solve_once(p, excluded, true)) {
    res.message = "the robust least-squares pass failed";
    return res;
  }
  // A bad start can converge to the mirror image; reflections are exact symmetries of the ranges, so
  // put the solution back on the side the gauge names (known points already fix the handedness).
  const bool free_z = res.gauge_kind == GaugeKind::kFree;
  const bool mirror_free = res.gauge_kind != GaugeKind::kKnownPoints;
  auto unmirror = [&] {
    if (!mirror_free) return;
    if (p.x[static_cast<size_t>(ip)][1] < 0)
      for (auto& xi : p.x) xi[1] = -xi[1];
    double zsum = 0;
    for (const auto& xi : p.x) zsum += xi[2];
    if (free_z && zsum < 0)
      for (auto& xi : p.x) xi[2] = -xi[2];
  };
  unmirror();
  for (int rejected = 0;;) {
    if (!solve_once(p, excluded, false)) {
      res.message = "the least-squares solve failed";
      return res;
    }
    unmirror();
    lin = linearise(p, excluded);
    const Eigen::MatrixXd normal = lin.j.transpose() * lin.j;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(normal);
    const double lmax = es.eigenvalues().maxCoeff(), lmin = es.eigenvalues().minCoeff();
    if (!(lmin > lmax * 1e-12)) {
      res.message = weak_anchor(p, es.eigenvectors().col(0));
      return res;
    }
    cov = es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    std::fill(redundancy.begin(), redundancy.end(), kNaN);
    std::fill(wstd.begin(), wstd.end(), kNaN);
    int worst = -1;
    double worst_w = 0;
    for (Eigen::Index row = 0; row < lin.j.rows(); ++row) {
      const int e = lin.row_edge[static_cast<size_t>(row)];
      if (e < 0) continue;
      const double r = 1.0 - lin.j.row(row).dot(cov * lin.j.row(row).transpose());
      redundancy[static_cast<size_t>(e)] = std::clamp(r, 0.0, 1.0);
      if (r < o.min_redundancy) continue;
      const double w = lin.r(row) / std::sqrt(r);
      wstd[static_cast<size_t>(e)] = w;
      const double test = o.one_sided ? w : std::abs(w);
      if (test > worst_w) {
        worst_w = test;
        worst = e;
      }
    }
    bool reject = worst >= 0 && worst_w > o.outlier_threshold && rejected < max_reject;
    if (reject) {
      std::vector<bool> trial = excluded;
      trial[static_cast<size_t>(worst)] = true;
      const std::vector<int> d2 = g.degrees(trial);
      reject = std::none_of(d2.begin(), d2.end(), [](int d) { return d < 3; });  // never lose an anchor
      if (reject) {
        excluded = trial;
        ++rejected;
        continue;
      }
    }
    break;
  }
  // Report.
  double ss = 0;
  int used = 0;
  for (size_t k = 0; k < g.edges.size(); ++k) {
    const RangeEdge& e = g.edges[k];
    RangeCheck& rc = res.ranges[static_cast<size_t>(e.source)];
    rc.residual = e.range - (pos(p, e.i) - pos(p, e.j)).norm() - p.b[static_cast<size_t>(e.i)] -
                  p.b[static_cast<size_t>(e.j)];
    rc.redundancy = redundancy[k];
    rc.standardised = wstd[k];
    rc.flagged = excluded[k];
    if (excluded[k]) {
      // Tested against the solution without it: its standardised residual is e / (σ·√(1 + jᵀ C j)).
      const Vec3 d = pos(p, e.i) - pos(p, e.j);
      const Vec3 u = d.normalized();
      Eigen::VectorXd row = Eigen::VectorXd::Zero(p.layout.columns);
      for (int q = 0; q < 3; ++q) {
        if (int ci = p.layout.col[static_cast<size_t>(e.i)][static_cast<size_t>(q)]; ci >= 0) row(ci) += u[q];
        if (int cj = p.layout.col[static_cast<size_t>(e.j)][static_cast<size_t>(q)]; cj >= 0) row(cj) -= u[q];
      }
      row /= e.sigma;
      rc.standardised = rc.residual / e.sigma / std::sqrt(1.0 + row.dot(cov * row));
      ++res.flagged;
    } else {
      ss += rc.residual * rc.residual;
      ++used;
    }
  }
  res.rms_residual = used > 0 ? std::sqrt(ss / used) : kNaN;
  res.chi2 = lin.r.squaredNorm();
  res.dof = static_cast<int>(lin.j.rows()) - p.layout.columns;
  for (int i = 0; i < n; ++i) {
    CalibratedAnchor a;
    a.id = g.ids[static_cast<size_t>(i)];
    a.position = pos(p, i);
    a.cov = Mat3::Zero();
    for (int q = 0; q < 3; ++q)
      for (int s = 0; s < 3; ++s) {
        const int cq = p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(q)];
        const int cs = p.layout.col[static_cast<size_t>(i)][static_cast<size_t>(s)];
        if (cq >= 0 && cs >= 0) a.cov(q, s) = cov(cq, cs);
      }
    a.delay = p.b[static_cast<size_t>(i)];
    if (const int cd = p.layout.delay_col[static_cast<size_t>(i)]; cd >= 0)
      a.delay_sigma = std::sqrt(cov(cd, cd));
    res.anchors.push_back(a);
  }
  res.ok = true;
  return res;
}

}  // namespace rtls::calib
