// What a one-shot solver returns: a status that says why it failed, or a position with its covariance
// and the information a Fix needs. Allocation-free so that it can sit in a hot loop.
#pragma once

#include <cstdint>

#include "rtls/core/fix.hpp"
#include "rtls/core/types.hpp"

namespace rtls {

enum class SolveStatus : uint8_t {
  kOk,
  kTooFewMeasurements,   ///< fewer measurements than unknowns for this method
  kTooManyMeasurements,  ///< above kMaxMeasurements
  kDegenerateGeometry,   ///< collinear / coplanar anchors, parallel rays, ... (see weak_direction)
  kNoSolution,           ///< no admissible root (e.g. all roots behind a sensor or with negative range)
  kNoConvergence,        ///< iteration diverged or produced non-finite values
  kInvalidInput,         ///< NaN / inf values, unknown anchor index, non-positive sigma
  kUnsupported,          ///< the method does not take this kind of measurement
};

const char* status_name(SolveStatus s);

struct SolveResult {
  SolveStatus status = SolveStatus::kInvalidInput;
  Vec3 p = nan_vec3();
  Mat3 cov = nan_mat3();  ///< m²; from the measurement noise model (not rescaled by the residual)
  int iterations = 0;
  double residual_rms = kNaN;  ///< RMS of the raw residuals at p (m for ranges/TDOA, rad for AoA)
  double chi2 = kNaN;          ///< Σ of squared whitened residuals at p
  int dof = 0;                 ///< rows − unknowns
  uint32_t flags = 0;          ///< fix_flag bits
  Vec3 weak_direction =
      Vec3::Zero();  ///< unit vector of the least observable direction when kWeakGeometry/kDegenerate
  Vec3 alternative = nan_vec3();  ///< the other root when kAmbiguous
  uint64_t used = 0;              ///< bit i: measurement i (ranges, then tdoas, then aoas) contributed
  const char* message = "";       ///< static text explaining a failure

  bool ok() const { return status == SolveStatus::kOk; }
};

/// A failed result with a static explanation.
inline SolveResult failed(SolveStatus status, const char* message) {
  SolveResult r;
  r.status = status;
  r.message = message;
  return r;
}

}  // namespace rtls
