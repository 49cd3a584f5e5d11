#include "calib/calibration_problem.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <cmath>

#include "calib/ceres_loss.hpp"
#include "rtls/models/range_model.hpp"

namespace rtls::calib::detail {
namespace {

// An inter-anchor range is the range model with anchor i in the tag's place (models/range_model.hpp):
// h = |a_i − a_j|, ∂h/∂a_i the model's tag Jacobian, ∂h/∂a_j its anchor Jacobian.
models::Prediction<1, 1> edge_model(const Vec3& ai, const Vec3& aj) {
  return models::Model<RangeMeas>::predict(RangeMeas{}, {aj}, ai);
}

// r = (|a_i − a_j| + δ_i + δ_j − range) / σ with the model's analytic Jacobians. Coinciding anchors
// (only ever a degenerate start) give a zero gradient instead of the model's undefined direction.
class InterAnchorRangeCost final : public ceres::SizedCostFunction<1, 3, 3, 1, 1> {
 public:
  InterAnchorRangeCost(double range, double sigma) : range_(range), inv_sigma_(1.0 / sigma) {}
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

struct AnchorPriorCost {
  Vec3 value;
  std::array<bool, 3> given;
  double sigma;
  template <typename T>
  bool operator()(const T* a, T* res) const {
    for (int k = 0; k < 3; ++k) res[k] = given[k] ? (a[k] - T(value[k])) / T(sigma) : T(0);
    return true;
  }
};

}  // namespace

bool given(const AnchorPrior* a, int k) {
  if (a == nullptr) return false;
  return std::isfinite(k == 0 ? a->x : (k == 1 ? a->y : a->z));
}
double prior_value(const AnchorPrior& a, int k) { return k == 0 ? a.x : (k == 1 ? a.y : a.z); }

double edge_length(const Problem& p, int i, int j) { return edge_model(pos(p, i), pos(p, j)).value(0); }

double edge_residual(const Problem& p, const RangeEdge& e) {
  return e.range - edge_length(p, e.i, e.j) - p.b[static_cast<size_t>(e.i)] - p.b[static_cast<size_t>(e.j)];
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
    auto* cost = new InterAnchorRangeCost(e.range, e.sigma);
    ceres::LossFunction* loss = robust ? make_ceres_loss(p.o.loss, p.o.loss_scale) : nullptr;
    problem.AddResidualBlock(cost, loss, p.x[static_cast<size_t>(e.i)].data(),
                             p.x[static_cast<size_t>(e.j)].data(), &p.b[static_cast<size_t>(e.i)],
                             &p.b[static_cast<size_t>(e.j)]);
  }
  for (int i = 0; i < n; ++i) {
    const AnchorPrior* a = p.prior[static_cast<size_t>(i)];
    if (a != nullptr && a->sigma > 0) {
      AnchorPriorCost pc{Vec3(a->x, a->y, a->z), {given(a, 0), given(a, 1), given(a, 2)}, a->sigma};
      for (int k = 0; k < 3; ++k)
        if (!pc.given[static_cast<size_t>(k)]) pc.value[k] = 0;
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<AnchorPriorCost, 3, 3>(new AnchorPriorCost(pc)), nullptr,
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

}  // namespace rtls::calib::detail
