// Which directions of the anchor block a calibration's data actually measure, and a move restricted to
// them. After a bundle adjustment (tag path and offsets marginalised) the anchors have the posterior
// information  Λ_post = P⁻¹ = Λ_data + Λ_prior,  Λ_prior = S⁻², S = diag(σ_prior per coordinate).
// In prior-whitened coordinates u = S⁻¹(a − a⁰) the data information is  S Λ_data S = V diag(λ) Vᵀ:
// λ_j is the data/prior information ratio along mode v_j. Linearised, the joint optimum moves u by
// λ_j/(1 + λ_j) of the data's own estimate along v_j, and because the v_j are also eigenvectors of the
// whole Hessian I + S Λ_data S, holding the modes with λ_j < κ at the prior is the exact optimum of the
// constrained problem: an orthogonal projection of the unconstrained move in whitened coordinates.
// Why hold them: a mode the data barely see (a tag circling inside the constellation leaves a radial
// "breathing" of all anchors almost invisible) is moved by model errors (per-anchor biases, heavy
// tails) rather than by information, so the operator's prior is the better estimate there.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace rtls::calib {

struct AnchorModes {
  Eigen::VectorXd ratio;  ///< λ_j, ascending (0 for gauge modes the data cannot see)
  Eigen::MatrixXd basis;  ///< whitened modes v_j as columns (orthonormal)
  Eigen::VectorXd scale;  ///< S: prior σ per coordinate (m)
};

/// Modes of the anchor block from its posterior covariance (3m × 3m, m free anchors, coordinates
/// x0,y0,z0,x1,...) and the prior σ per coordinate. Empty if the sizes differ, a σ is not positive or
/// the covariance is not positive definite.
std::optional<AnchorModes> anchor_modes(const Eigen::MatrixXd& posterior_cov,
                                        const Eigen::VectorXd& prior_sigma);

/// How strongly the measurements see each mode: the RMS change of `measurements` measurements of 1σ
/// `sigma` per metre of anchor move along the mode (m/m). Unlike λ it does not grow with the number of
/// measurements, so a threshold on it does not let a long flight's correlated errors pass as information.
Eigen::VectorXd mode_sensitivity(const AnchorModes& modes, int measurements, double sigma);

/// The move `delta` (a − a⁰, m) with its components along the modes not kept removed (in whitened
/// coordinates): the linearised optimum with those modes held at the prior. Modes past keep.size() are held.
Eigen::VectorXd project_move(const AnchorModes& modes, const Eigen::VectorXd& delta,
                             const std::vector<bool>& keep);

/// S V diag(whitened_var) Vᵀ S: the covariance with the given variance along each whitened mode (1 =
/// the prior, 1/(1 + λ) = the posterior).
Eigen::MatrixXd mode_covariance(const AnchorModes& modes, const Eigen::VectorXd& whitened_var);

}  // namespace rtls::calib
