// Cramér–Rao lower bound of the position at a point: cov(p̂) ⪰ F⁻¹ for any unbiased estimator, with
// F = Jᵀ Q⁻¹ J from fisher.hpp. Reported as the 3 × 3 bound, its RMS sqrt(tr F⁻¹) (the bound on the
// RMS position error) and the per-axis 1σ sqrt([F⁻¹]_kk).
//
// Degenerate geometry (coplanar anchors with the tag in their plane, too few measurements, parallel AoA
// rays, ...) gives status kDegenerate with rms and sigma = +∞ and cov = NaN: a bound that does not exist
// is never reported as a finite number. Anchor-position uncertainty is not included.
#pragma once

#include "rtls/quality/fisher.hpp"

namespace rtls::quality {

/// F is called degenerate when λmin ≤ λmax / kMaxFisherCondition (or λmax ≤ 0, or F not finite).
/// The solvers use the same limit (SolveOptions::max_condition² = 1e12) to reject a fix.
inline constexpr double kMaxFisherCondition = 1e12;

struct Crlb {
  CrlbStatus status = CrlbStatus::kInvalidInput;
  int dims = 3;
  Mat3 information = nan_mat3();       ///< F (1/m²); 2D: z row/column zero
  Mat3 cov = nan_mat3();               ///< F⁻¹ (m²); 2D: the inverse of the x, y block, z row/column zero
  double rms = kNaN;                   ///< sqrt(tr F⁻¹) (m), "crlb_rms"
  Vec3 sigma = nan_vec3();             ///< sqrt(diag F⁻¹) (m); 2D: z = 0
  double condition = kNaN;             ///< λmax / λmin of the dims × dims information
  Vec3 weak_direction = Vec3::Zero();  ///< eigenvector of λmin (the least observable direction)
  int rows = 0;                        ///< informative rows
  bool redundant_tdoa = false;         ///< see Fisher::redundant_tdoa
  const char* message = "";

  bool ok() const { return status == CrlbStatus::kOk; }
};

/// The bound from a given information matrix (used by crlb, dop and the paper-formula comparison).
/// Only the top-left dims × dims block of information is used.
Crlb crlb_from_fisher(const Mat3& information, int dims = 3);

/// CRLB of the set m at p. The measured values in m are ignored; sigmas, weights and the TDOA noise
/// model are used exactly as the solvers use them (models::noise_covariance).
Crlb crlb(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, const NoiseModel& noise,
          int dims = 3);

}  // namespace rtls::quality
