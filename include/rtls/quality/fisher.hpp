// Fisher information of a measurement set at a point p, F = Jᵀ Q⁻¹ J (3 × 3, position only).
//
//   J = ∂h/∂p stacked by models::linearize (ranges, TDOAs, AoA azimuth/elevation rows),
//   Q = models::noise_covariance (σ after defaults and weights; correlated TDOAs: Q = D·diag(σ_arr²)·Dᵀ).
//
// For Gaussian noise with a covariance that does not depend on p this is the exact FIM of the position;
// docs/crlb.md gives the closed forms per kind. Per-point evaluation does not allocate: every matrix is
// a fixed-capacity RowsMat / RowsSquare on the stack.
#pragma once

#include <cstdint>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/noise_model.hpp"

namespace rtls::quality {

enum class CrlbStatus : uint8_t {
  kOk,
  kDegenerate,    ///< F is singular or too ill-conditioned (a direction is unobservable): the bound is ∞
  kInvalidInput,  ///< unknown anchor index, non-finite values, non-positive σ or weight, too many rows
};

const char* crlb_status_name(CrlbStatus s);

struct Fisher {
  CrlbStatus status = CrlbStatus::kInvalidInput;  ///< kOk or kInvalidInput (degeneracy is judged by crlb)
  Mat3 information = nan_mat3();  ///< F, 1/m²; in 2D (dims = 2) the z row and column are zero
  int rows = 0;                   ///< rows that carried information (rows whose model was defined at p)
  /// Q was singular (redundant correlated TDOAs, e.g. all pairs) and F = Jᵀ Q⁺ J used its pseudo-inverse.
  /// Exact, because every TDOA row of J lies in the range of D (J_tdoa = D·U, U = stacked u_iᵀ).
  bool redundant_tdoa = false;
  const char* message = "";  ///< static text when status != kOk
};

/// dims = 3, or 2 for the fixed-height mode (z known: the information of (x, y) is the x, y block of F).
Fisher fisher_information(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p,
                          const NoiseModel& noise, int dims = 3);

}  // namespace rtls::quality
