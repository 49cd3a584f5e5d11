// The two steps of the corrected Chan-style TDOA WLS (tdoa-wls-crlb-autopositioning.md §3.2–3.3), exposed
// for tests (TC-2, TC-4, TC-8). solve_chan (solvers.hpp) chains them.
//
// Step 1: unknown θ_a = (x, y, z, r_1) (z fixed in 2D), rows G_a θ_a = h with G_a = [a_i − a_1, d_{i,1}];
//   θ_a = (G_aᵀΨ⁻¹G_a)⁻¹ G_aᵀΨ⁻¹ h solved by whitening with chol(Ψ) and a rank-checked QR (never by forming
//   or multiplying a normal matrix), first with Ψ = Q, then with Ψ = B Q B, B = diag(‖p̂ − a_i‖).
//   cov(θ_a) = (G_aᵀΨ⁻¹G_a)⁻¹ from the triangular factor.
// Step 2: h' = ((θ_k − a_1,k)², r_1² [− (H − z_1)² in 2D]), G' = [I; 1ᵀ], θ' = squared offsets from a_1,
//   Ψ' = 4 B' cov(θ_a) B' + 2 cov(θ_a)∘cov(θ_a) with B' = diag(θ_a − a_1, r_1). The second term is the
//   second-order variance of the squared estimates (e⊙e); it keeps Ψ' positive definite when a coordinate
//   of p − a_1 is ≈ 0 (the B'-singular guard of §3.3) and does not change a noise-free solution.
//   p_k = a_1,k + sign(θ_a,k − a_1,k)·sqrt(max(θ'_k, 0)); a coordinate whose step-1 offset from a_1 is
//   within 3σ of zero keeps its step-1 value (its sign, and the square root, are not reliable there).
#pragma once

#include <Eigen/Core>

#include "rtls/solve/tdoa_closed_form.hpp"

namespace rtls::tdoa {

struct ChanStep1 {
  SolveStatus status = SolveStatus::kOk;
  const char* message = "";
  /// (x, y, z, r_1), absolute position; in 2D z = H and row/column 2 of cov are zero.
  Eigen::Vector4d theta = Eigen::Vector4d::Constant(kNaN);
  Eigen::Matrix4d cov = Eigen::Matrix4d::Constant(kNaN);
  int rank = 0;  ///< numerical rank of G_a (4 needed in 3D, 3 in 2D)
};

/// Step 1 with `passes` WLS solves: 1 = Ψ ≈ Q only, 2 = then Ψ = B Q B (the default of solve_chan).
ChanStep1 chan_step1(const ReferencedTdoas& sys, int passes = 2);

struct ChanStep2 {
  Vec3 p = nan_vec3();   ///< absolute position
  bool clamped = false;  ///< a negative θ' component was clamped to 0
  bool ok = false;       ///< false if Ψ' was not positive definite (p then holds the step-1 position)
};

ChanStep2 chan_step2(const ReferencedTdoas& sys, const ChanStep1& step1);

}  // namespace rtls::tdoa
