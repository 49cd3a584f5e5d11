// Tag-assisted anchor refinement: a bundle adjustment on Ceres of the anchor positions jointly with the
// path of a tag moved through the site, from its ranges or TDOAs (any mix per epoch).
//   unknowns  a_i (each anchor), p_k (the tag at each epoch), optionally an offset o_i per anchor
//   range     r = |p_k − a_i| + o_i                          (σ from the measurement or NoiseModel)
//   TDOA      d = |p_k − a_B| − |p_k − a_A| + o_B − o_A       (offsets: the first anchor's is held at 0)
//   prior     a_i ~ N(a_i⁰, diag(σ_i, σ_i, σ_h)²)   (σ_i = 0 holds the anchor fixed; the priors also
//             fix the gauge; σ_h = height_sigma when the heights are known better, else σ_i)
//   site      p_k ~ N(p_k⁰, (10 m)² I)   (only keeps the covariance defined for an emptied epoch)
//   motion    (p_{k+1} − p_k) ~ N(0, (σ_v·Δt)² I)   when smooth_sigma > 0, within one flight
//   offsets   o_i ~ N(0, σ_o²)                        when offset_sigma > 0 (else free)
// Several flights over the same anchors are adjusted jointly (one path each). With systematic_error
// β > 0 the anchors then move only along the modes the flights measure better than the prior despite
// β (β / sensitivity < prior σ along the mode, anchor_modes.hpp) and the paths are re-solved on those
// anchors: a mode the flights barely see stays where the operator put it instead of following the
// model errors; its covariance is the prior's, a moved mode's is the posterior plus (β / s)².
// Measurements go through a Cauchy loss (real UWB errors are heavy-tailed). Epoch starts come from the
// one-shot solvers on the initial anchors; epochs they cannot solve are left out.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rtls/calib/anchor_modes.hpp"
#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"

namespace rtls::calib {

struct TagAssistedOptions {
  double prior_sigma = 0.3;          ///< m, 1σ of every anchor's initial position
  std::vector<double> anchor_sigma;  ///< per anchor (overrides prior_sigma when non-empty); 0 = fixed
  double smooth_sigma = 0;           ///< m/s; 0 = no motion model
  Loss loss = Loss::kCauchy;         ///< loss of every measurement (models/robust_loss.hpp)
  double loss_scale = 2.0;           ///< its threshold, in σ of each measurement
  bool estimate_offsets = false;
  NoiseModel noise;          ///< defaults for measurements without sigma
  double min_height = -1e9;  ///< m; epochs whose start fix is lower are not used (ground phase)
  int max_iterations = 50;
  double offset_sigma = 0;  ///< m, prior 1σ of each offset; 0 = free (the first held for TDOAs)
  /// m: errors of the measurements that do not average out over a flight (per-anchor biases, antenna
  /// pattern). A mode of sensitivity s (anchor_modes.hpp) is then only known to ≈ β / s; it is moved
  /// only when that is below the prior σ along it, else held at the prior. 0 = every mode moves.
  double systematic_error = 0;
  double height_sigma = 0;  ///< m, 1σ of the anchor heights when known better (tape); 0 = as the rest
  int epoch_stride = 1;     ///< use every k-th usable epoch of each flight
};

struct TagAssistedResult {
  bool ok = false;
  std::string message;
  AnchorSet anchors;             ///< refined (ids and delays as given)
  std::vector<Mat3> anchor_cov;  ///< m², NaN if Ceres could not compute it
  std::vector<double> offsets;   ///< m, per anchor (0 when not estimated)
  std::vector<double> t;         ///< epoch times used
  std::vector<Vec3> path;        ///< refined tag positions at t
  double rms_before = 0,
         rms_after = 0;            ///< m, RMS of the measurement residuals (inliers, |e| < 3 loss scales)
  std::vector<int> flight;         ///< flight index of each path epoch
  std::vector<double> mode_ratio;  ///< data/prior information ratio of each anchor mode, ascending
  std::vector<double> mode_sensitivity;  ///< m/m of each mode (anchor_modes.hpp)
  std::vector<bool> mode_moved;          ///< per mode: moved (true) or held at the prior
  std::optional<AnchorModes> modes;      ///< of the free anchors, in their order
  int modes_kept = 0;                    ///< modes moved (all when systematic_error = 0)
  int epochs_used = 0;
  int measurements_used = 0;
};

TagAssistedResult refine_with_tag(const AnchorSet& initial, std::span<const Epoch> epochs,
                                  const TagAssistedOptions& options);
/// Several flights over the same anchors, adjusted jointly (no motion model across flights).
TagAssistedResult refine_with_tag(const AnchorSet& initial, std::span<const std::vector<Epoch>> flights,
                                  const TagAssistedOptions& options);

}  // namespace rtls::calib
