// Unscented measurement update (Wan & van der Merwe, additive noise). The motion models are linear,
// so only the measurement function is propagated through sigma points; prediction is the KF's.
//
//   λ = α²(n + κ) − n;  X_0 = x,  X_±i = x ± (sqrt((n + λ) P))_i
//   W_0^m = λ/(n + λ),  W_0^c = W_0^m + 1 − α² + β,  W_i = 1/(2(n + λ))
//   ẑ = Σ W^m Z_i,  S = Σ W^c (Z_i − ẑ)(Z_i − ẑ)ᵀ + R,  P_xz = Σ W^c (X_i − x)(Z_i − ẑ)ᵀ
//   K = P_xz S⁻¹,  x ← x + K (z − ẑ),  P ← P − K S Kᵀ (symmetrised, checked positive definite)
//
// Defaults α = 1, β = 2, κ = 0 give λ = 0: W_0^m = 0, W_0^c = 2, W_i = 1/(2n), all positive, and
// points one standard deviation · sqrt(n) out, where the range nonlinearity is actually sampled.
// The dissertation's (MATLAB's) α = 1e-3, κ = 0 give λ = −n(1 − 10⁻⁶): W_0^m ≈ −10⁶, W_i ≈ 10⁵ / n, so
// ẑ and S are differences of numbers ~10⁶ times larger than the result (about 6 of the 16 digits
// are lost, and S or P can lose positive definiteness), while the points sit 0.1–0.3 % of a σ from
// the mean: the transform degenerates to a central-difference linearisation, i.e. an EKF, at
// extra cost and risk. In 3D CA (n = 9) the spread is still only 0.3 % of σ.
#pragma once

#include "rtls/core/anchor.hpp"
#include "rtls/track/kalman_update.hpp"
#include "rtls/track/observation.hpp"

namespace rtls::track {

struct UkfParams {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 0.0;
};

struct UkfWeights {
  double lambda = 0.0;
  double wm0 = 0.0, wc0 = 0.0, wi = 0.0;
};
UkfWeights ukf_weights(const UkfParams& p, int n);

/// Predicted measurement statistics of the rows (at the state's sigma points).
struct UnscentedPrediction {
  int rows = 0;
  RowsVec z_hat;    ///< predicted measurements
  RowsVec nu;       ///< z − ẑ (angles wrapped)
  RowsSquare s_h;   ///< Σ W^c (Z − ẑ)(Z − ẑ)ᵀ, without R
  ObsMat pxz_t;     ///< P_xzᵀ (rows × n)
  bool ok = false;  ///< P was positive definite and every row was defined at every point
};

/// Computes the statistics of rows[0..m) at the current state.
void unscented_predict(const TrackState& s, const UkfParams& params, const AnchorSet& anchors,
                       const ScalarObs* rows, int m, UnscentedPrediction& out);

/// Applies the update with the chosen rows (mask) and their (possibly inflated) variances r_diag.
/// Returns false (state untouched) if S is not positive definite or P would lose definiteness.
bool unscented_update(TrackState& s, const UnscentedPrediction& up, const RowsVec& r_diag, const bool* use);

}  // namespace rtls::track
