#include "rtls/calib/anchor_modes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

namespace rtls::calib {

std::optional<AnchorModes> anchor_modes(const Eigen::MatrixXd& posterior_cov, const Eigen::VectorXd& prior_sigma) {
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

Eigen::VectorXd project_move(const AnchorModes& modes, const Eigen::VectorXd& delta, double min_ratio, int* kept) {
  const Eigen::VectorXd u = delta.cwiseQuotient(modes.scale);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(u.size());
  int k = 0;
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    if (modes.ratio[j] < min_ratio) continue;
    out += modes.basis.col(j) * modes.basis.col(j).dot(u);
    ++k;
  }
  if (kept != nullptr) *kept = k;
  return out.cwiseProduct(modes.scale);
}

Eigen::MatrixXd projected_covariance(const AnchorModes& modes, double min_ratio) {
  Eigen::VectorXd var(modes.ratio.size());
  for (Eigen::Index j = 0; j < var.size(); ++j)
    var[j] = modes.ratio[j] < min_ratio ? 1.0 : 1.0 / (1.0 + modes.ratio[j]);
  const Eigen::MatrixXd w = modes.basis * var.asDiagonal() * modes.basis.transpose();
  return modes.scale.asDiagonal() * w * modes.scale.asDiagonal();
}

}  // namespace rtls::calib
