// Observability of a fix from its information matrix F = Jᵀ Q⁻¹ J. Used by every solver so that a
// degenerate layout (collinear / coplanar anchors, parallel rays, tag on a baseline extension) becomes
// a clear status or a flag with the unobservable direction, never a silently wrong position.
#pragma once

#include <optional>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/solve/result.hpp"

namespace rtls {

struct GeometryCheck {
  SolveStatus status = SolveStatus::kOk;  ///< kOk or kDegenerateGeometry
  uint32_t flags = 0;                     ///< fix_flag::kWeakGeometry when ill-conditioned
  double condition = kNaN;                ///< λmax / λmin of the (dims × dims) information matrix
  Vec3 weak_direction = Vec3::Zero();     ///< eigenvector of the smallest eigenvalue
  Mat3 cov = nan_mat3();                  ///< F⁻¹ (zero z row/column in 2D)
};

/// The checks every solver makes before anything else: epoch size, valid indices / finite values /
/// sigmas (models::validate), a finite fixed height. Returns the failure, or nothing when the input is fine.
std::optional<SolveResult> check_input(const AnchorSet& anchors, const MeasurementView& m,
                                       const SolveOptions& o);

/// dims = 3, or 2 for the fixed-height mode (only the x, y block of F is used).
GeometryCheck check_information(const Mat3& information, int dims, double max_condition);

/// Linearises the epoch at p and returns the check of F = Jᵀ Q⁻¹ J there, plus chi² and the raw
/// residual RMS. The covariance a closed-form solver reports comes from here.
struct PointQuality {
  GeometryCheck geometry;
  double chi2 = kNaN;
  double residual_rms = kNaN;
  int rows = 0;
  bool noise_ok = true;  ///< false if the noise covariance was not positive definite
};
PointQuality evaluate_point(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p,
                            const SolveOptions& options);

/// Fills the fields of a result from evaluate_point (cov, chi², residual, dof, flags, status).
void finish_result(const AnchorSet& anchors, const MeasurementView& m, const SolveOptions& options,
                   SolveResult& result);

}  // namespace rtls
