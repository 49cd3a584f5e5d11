#include "rtls/calib/anchor_modes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace rtls::calib {

std::optional<AnchorModes> anchor_modes(const Eigen::MatrixXd& posterior_cov,
                                        const Eigen::VectorXd& prior_sigma) {
  const Eigen::Index d = prior_sigma.size();
  if (d == 0 || posterior_cov.rows() != d || posterior_cov.cols() != d || !posterior_cov.allFinite() ||
      (prior_sigma.array() <= 0).any())
    return std::nullopt;
  // Whitened posterior covariance S⁻¹ P S⁻¹ = (I + S Λ_data S)⁻¹: same eigenvectors, λ = 1/μ − 1.
  const Eigen::VectorXd inv = prior_sigma.cwiseInverse();
  Eigen::MatrixXd w = inv.asDiagonal() * posterior_cov * inv.asDiagonal();
  w = 0.5 * (w + w.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(w);
  if (es.info() != Eigen::Success || es.eigenvalues().minCoeff() <= 0) return std::nullopt;
  AnchorModes m;
  m.scale = prior_sigma;
  m.ratio.resize(d);
  m.basis.resize(d, d);
  // Eigen sorts μ ascending, so λ descends: store reversed to get λ ascending.
  for (Eigen::Index j = 0; j < d; ++j) {
    const Eigen::Index src = d - 1 - j;
    m.ratio[j] = std::max(0.0, 1.0 / es.eigenvalues()[src] - 1.0);
    m.basis.col(j) = es.eigenvectors().col(src);
  }
  return m;
}

Eigen::VectorXd mode_sensitivity(const AnchorModes& modes, int measurements, double sigma) {
  Eigen::VectorXd s(modes.ratio.size());
  for (Eigen::Index j = 0; j < s.size(); ++j) {
    // Data information along the physical unit direction S v / |S v| is λ / |S v|².
    const double len2 = modes.scale.cwiseProduct(modes.basis.col(j)).squaredNorm();
    s[j] = measurements > 0 ? sigma * std::sqrt(modes.ratio[j] / (len2 * measurements)) : 0.0;
  }
  return s;
}

Eigen::VectorXd project_move(const AnchorModes& modes, const Eigen::VectorXd& delta,
                             const std::vector<bool>& keep) {
  const Eigen::VectorXd u = delta.cwiseQuotient(modes.scale);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(u.size());
  for (Eigen::Index j = 0; j < u.size(); ++j)
    if (static_cast<size_t>(j) < keep.size() && keep[static_cast<size_t>(j)])
      out += modes.basis.col(j) * modes.basis.col(j).dot(u);
  return out.cwiseProduct(modes.scale);
}

Eigen::MatrixXd mode_covariance(const AnchorModes& modes, const Eigen::VectorXd& whitened_var) {
  const Eigen::MatrixXd w = modes.basis * whitened_var.asDiagonal() * modes.basis.transpose();
  return modes.scale.asDiagonal() * w * modes.scale.asDiagonal();
}

}  // namespace rtls::calib
