// What anchor-position uncertainty costs a tag: the CRLB with uncertain anchors and the error of a
// solver that takes the surveyed anchors as exact (K. C. Ho's formulation; docs/calibration.md).
//
//   J_p = ∂h/∂p (models::linearize), J_a = ∂h/∂a over all anchor coordinates (3 per anchor),
//   Q the measurement noise covariance, Σ_a the anchor covariance (e.g. from calib::calibrate_anchors).
//   known anchors              F   = J_pᵀ Q⁻¹ J_p
//   anchors estimated jointly  F_a = J_pᵀ (Q + J_a Σ_a J_aᵀ)⁻¹ J_p            (bound on p, Schur complement)
//   anchors taken as exact     C   = F⁻¹ + F⁻¹ J_pᵀ Q⁻¹ J_a Σ_a J_aᵀ Q⁻¹ J_p F⁻¹  (covariance of that WLS)
// Anchors are independent of each other here (one 3 × 3 block each). Dynamic-size matrices: this is a
// planning / reporting tool, not a hot path.
#pragma once

#include <span>

#include "rtls/quality/crlb.hpp"

namespace rtls::quality {

struct AnchorUncertaintyBound {
  Crlb known;                           ///< the ordinary bound (anchors exact)
  Crlb with_anchors;                    ///< bound when the anchor errors are part of the problem (F_a)
  Mat3 exact_assumed_cov = nan_mat3();  ///< C: covariance of the WLS fix that ignores anchor errors
  double exact_assumed_rms = kNaN;      ///< sqrt(tr C)
  bool ok() const { return known.ok() && with_anchors.ok(); }
};

/// anchor_cov[i] is the covariance of anchor i (m²); its size must equal anchors.size(), else
/// kInvalidInput. dims = 2 uses the x, y block as crlb() does.
AnchorUncertaintyBound crlb_with_anchor_uncertainty(const AnchorSet& anchors, const MeasurementView& m,
                                                    const Vec3& p, const NoiseModel& noise,
                                                    std::span<const Mat3> anchor_cov, int dims = 3);

}  // namespace rtls::quality
