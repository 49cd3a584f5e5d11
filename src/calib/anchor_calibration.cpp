#include "rtls/calib/anchor_calibration.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "calib/ceres_loss.hpp"
#include "calib/gauge_frame.hpp"
#include "rtls/calib/mds.hpp"
#include "rtls/calib/range_graph.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/models/range_model.hpp"

namespace rtls::calib {
namespace {

// An inter-anchor range is the range model with anchor i in the tag's place (models/range_model.hpp):
// h = |a_i − a_j|, ∂h/∂a_i the model's tag Jacobian, ∂h/∂a_j its anchor Jacobian.
models::Prediction<1, 1> edge_model(const Vec3& ai, const Vec3& aj) {
  return models::Model<RangeMeas>::predict(RangeMeas{}, {aj}, ai);
}

// r = (|a_i − a_j| + δ_i + δ_j − range) / σ with the model's analytic Jacobians. Coinciding anchors
// (only ever a degenerate start) give a zero gradient instead of the model's undefined direction.
class RangeCost final : public ceres::SizedCostFunction<1, 3, 3, 1, 1> {
 public:
  RangeCost(double range, double sigma) : range_(range), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(const double* const* x, double* r, double** j) const override {
    const auto h = edge_model(Eigen::Map<const Vec3>(x[0]), Eigen::Map<const Vec3>(x[1]));
    r[0] = (h.value(0) + x[2][0] + x[3][0] - range_) * inv_sigma_;
    if (j == nullptr) return true;
    for (int q = 0; q < 3; ++q) {
      if (j[0] != nullptr) j[0][q] = h.tag(0, q) * inv_sigma_;
      if (j[1] != nullptr) j[1][q] = h.anchor[0](0, q) * inv_sigma_;
    }
    if (j[2] != nullptr) j[2][0] = inv_sigma_;
    if (j[3] != nullptr) j[3][0] = inv_sigma_;
    return true;
  }

 private:
  double range_, inv_sigma_;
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

// No anchor position known: the gauge is fixed by three anchors (origin, +X, the XY plane).
std::string free_gauge(Problem& p, Eigen::MatrixX3d& x, int o, int ax, int pl, GaugeKind& kind,
                       std::string& gauge) {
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
  return "";
}

// Anchors of known height give the vertical; x and y stay free up to the origin and the +X direction.
std::string height_gauge(Problem& p, Eigen::MatrixX3d& x, const std::vector<int>& height_idx, int o, int ax,
                         int pl, GaugeKind& kind, std::string& gauge) {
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
  return "";
}

// Start values (the aligned MDS, fixed coordinates at their prior) and the column of every free unknown.
void start_and_columns(Problem& p, const Eigen::MatrixX3d& x) {
  const int n = p.g.size();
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
}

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
    const std::string err = height_idx.empty() ? free_gauge(p, x, o, ax, pl, kind, gauge)
                                               : height_gauge(p, x, height_idx, o, ax, pl, kind, gauge);
    if (!err.empty()) return err;
  }
  start_and_columns(p, x);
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
    auto* cost = new RangeCost(e.range, e.sigma);
    ceres::LossFunction* loss = robust ? make_ceres_loss(p.o.loss, p.o.loss_scale) : nullptr;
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

// ∂h/∂(free columns) of one inter-anchor range (the model's Jacobians placed in the layout's columns),
// with the two delays when they are estimated.
Eigen::RowVectorXd edge_row(const Problem& p, const RangeEdge& e, int columns) {
  const auto h = edge_model(pos(p, e.i), pos(p, e.j));
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(columns);
  for (int q = 0; q < 3; ++q) {
    if (int ci = p.layout.col[static_cast<size_t>(e.i)][static_cast<size_t>(q)]; ci >= 0)
      row(ci) += h.tag(0, q);
    if (int cj = p.layout.col[static_cast<size_t>(e.j)][static_cast<size_t>(q)]; cj >= 0)
      row(cj) += h.anchor[0](0, q);
  }
  if (p.o.estimate_delays) {
    row(p.layout.delay_col[static_cast<size_t>(e.i)]) += 1;
    row(p.layout.delay_col[static_cast<size_t>(e.j)]) += 1;
  }
  return row;
}

Linearised linearise(const Problem& p, const std::vector<bool>& excluded) {
  Linearised l;
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> res;
  const int c = p.layout.columns;
  for (size_t k = 0; k < p.g.edges.size(); ++k) {
    if (excluded[k]) continue;
    const RangeEdge& e = p.g.edges[k];
    const double dist = edge_model(pos(p, e.i), pos(p, e.j)).value(0);
    rows.push_back(edge_row(p, e, c) / e.sigma);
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
struct GaugeAnchors {
  int origin = 0, x_axis = 1, plane = 2;
};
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

// Reflections are exact symmetries of the ranges: put the solution back on the side the gauge names
// (known points already fix the handedness).
void unmirror(Problem& p, GaugeKind kind, int plane) {
  if (kind == GaugeKind::kKnownPoints) return;
  if (p.x[static_cast<size_t>(plane)][1] < 0)
    for (auto& xi : p.x) xi[1] = -xi[1];
  double zsum = 0;
  for (const auto& xi : p.x) zsum += xi[2];
  if (kind == GaugeKind::kFree && zsum < 0)
    for (auto& xi : p.x) xi[2] = -xi[2];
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
    rc.residual = e.range - edge_model(pos(p, e.i), pos(p, e.j)).value(0) - p.b[static_cast<size_t>(e.i)] -
                  p.b[static_cast<size_t>(e.j)];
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
  // The robust pass only gives a start near the consistent solution (a bad start can converge to the
  // mirror image); data snooping then runs on the plain least-squares fit, whose w statistics are the
  // ones with a known distribution.
  Snooping snooping;
  snooping.excluded.assign(g.edges.size(), false);
  if (!solve_once(p, snooping.excluded, true)) {
    res.message = "the robust least-squares pass failed";
    return res;
  }
  unmirror(p, res.gauge_kind, gauge.plane);
  res.message = snoop(p, res.gauge_kind, gauge.plane, snooping);
  if (!res.message.empty()) return res;
  report(p, snooping, res);
  res.ok = true;
  return res;
}

}  // namespace rtls::calib
