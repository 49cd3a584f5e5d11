#include "rtls/calib/mds.hpp"

#include <Eigen/Dense>
#include <cmath>

namespace rtls::calib {

MdsResult classical_mds(const Eigen::MatrixXd& d) {
  MdsResult out;
  const auto n = d.rows();
  if (n < 2 || d.cols() != n || !d.allFinite()) {
    out.message = "classical MDS needs a complete, finite square distance matrix";
    return out;
  }
  const Eigen::MatrixXd j =
      Eigen::MatrixXd::Identity(n, n) - Eigen::MatrixXd::Constant(n, n, 1.0 / static_cast<double>(n));
  const Eigen::MatrixXd b = -0.5 * j * d.cwiseProduct(d) * j;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (b + b.transpose()));
  out.x = Eigen::MatrixX3d::Zero(n, 3);
  const int dims = static_cast<int>(std::min<Eigen::Index>(3, n));
  for (int k = 0; k < dims; ++k) {  // eigenvalues ascending: take the largest three
    const Eigen::Index col = n - 1 - k;
    const double lambda = std::max(0.0, es.eigenvalues()(col));
    out.x.col(k) = es.eigenvectors().col(col) * std::sqrt(lambda);
  }
  out.ok = true;
  return out;
}

namespace {
double stress(const Eigen::MatrixXd& d, const Eigen::MatrixXd& w, const Eigen::MatrixX3d& x) {
  double s = 0;
  for (Eigen::Index i = 0; i < x.rows(); ++i)
    for (Eigen::Index k = i + 1; k < x.rows(); ++k)
      if (w(i, k) > 0) {
        const double e = (x.row(i) - x.row(k)).norm() - d(i, k);
        s += w(i, k) * e * e;
      }
  return s;
}
}  // namespace

MdsResult smacof(const Eigen::MatrixXd& d, const Eigen::MatrixXd& w, const Eigen::MatrixX3d& start,
                 int max_iterations, double tolerance) {
  MdsResult out;
  const auto n = start.rows();
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index k = 0; k < n; ++k)
      if (i != k && w(i, k) > 0) {
        v(i, k) = -w(i, k);
        v(i, i) += w(i, k);
      }
  // V is singular along 1 (translation); (V + 11ᵀ)⁻¹ − 11ᵀ/n² is its pseudo-inverse for a connected graph.
  const Eigen::MatrixXd ones = Eigen::MatrixXd::Constant(n, n, 1.0);
  const Eigen::MatrixXd vplus = (v + ones).inverse() - ones / static_cast<double>(n * n);
  out.x = start.rowwise() - start.colwise().mean();
  double s_prev = stress(d, w, out.x);
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    Eigen::MatrixXd bx = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index k = 0; k < n; ++k) {
        if (i == k || w(i, k) <= 0) continue;
        const double dist = (out.x.row(i) - out.x.row(k)).norm();
        if (dist > 1e-12) bx(i, k) = -w(i, k) * d(i, k) / dist;
      }
    for (Eigen::Index i = 0; i < n; ++i) bx(i, i) = -bx.row(i).sum();
    out.x = vplus * bx * out.x;
    const double s = stress(d, w, out.x);
    if (s_prev - s <= tolerance * std::max(1.0, s_prev)) {
      s_prev = s;
      break;
    }
    s_prev = s;
  }
  out.stress = s_prev;
  out.ok = out.x.allFinite();
  if (!out.ok) out.message = "SMACOF produced non-finite coordinates";
  return out;
}

MdsResult mds_initialise(const RangeGraph& graph, const std::vector<bool>& excluded) {
  MdsResult out;
  const int n = graph.size();
  if (n < 3) {
    out.message = "need at least three anchors";
    return out;
  }
  if (!graph.connected(excluded)) {
    out.message = "the measured pairs do not connect all anchors";
    return out;
  }
  const Eigen::MatrixXd measured = graph.pair_means(excluded);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd full = measured;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      if (i != k && std::isfinite(measured(i, k))) w(i, k) = 1.0;
      if (!std::isfinite(full(i, k))) full(i, k) = std::numeric_limits<double>::infinity();
    }
  for (int m = 0; m < n; ++m)  // Floyd–Warshall: a path length bounds the missing distance from above
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < n; ++k) full(i, k) = std::min(full(i, k), full(i, m) + full(m, k));
  MdsResult start = classical_mds(full);
  if (!start.ok) return start;
  return smacof(measured.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; }), w, start.x);
}

}  // namespace rtls::calib
