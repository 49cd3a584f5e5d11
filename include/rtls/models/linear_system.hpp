// The linearised measurement system of one epoch at a point p: stacked Jacobian rows, residuals
// z − h(p) and the noise covariance of the rows. GN, LM, the robust solver and the CRLB all build it
// the same way, from each kind's models::Model (models/kinds.hpp); nothing here names a kind.
//
// Row order: the order of MeasurementKinds (ranges, TDOAs, AoAs as azimuth then elevation row, …).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/types.hpp"
#include "rtls/models/noise_model.hpp"

namespace rtls::models {

struct LinearSystem {
  int rows = 0;
  RowsMat<3> jacobian;   ///< ∂h/∂p
  RowsVec residual;      ///< z − h(p); angles wrapped into (−π, π]
  int invalid_rows = 0;  ///< rows whose model was undefined at p (tag on an anchor, straight above a sensor)
};

/// Checks indices, finiteness and sigmas. Returns nullptr when fine, else a static message.
const char* validate(const AnchorSet& anchors, const MeasurementView& m);

/// Fills J and r at p. Invalid rows get a zero Jacobian and zero residual (they carry no information).
void linearize(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, LinearSystem& out);

/// ∂h/∂a of the stacked rows over every anchor coordinate (rows × 3·anchors.size(); anchor i in columns
/// 3i … 3i + 2), from each kind's anchor Jacobians. Dynamic size: for calibration and planning, not the
/// hot path. Rows whose model is undefined at p are zero.
void anchor_jacobian(const AnchorSet& anchors, const MeasurementView& m, const Vec3& p, Eigen::MatrixXd& out);

/// Noise covariance of the stacked rows. Ranges and angles are independent; TDOAs of one epoch are
/// correlated through shared anchors when noise.tdoa_noise == kCorrelated (see TdoaNoise).
void noise_covariance(const MeasurementView& m, const NoiseModel& noise, RowsSquare& q);

/// Turns J and r into whitened form L⁻¹J, L⁻¹r with Q = L·Lᵀ; cheap when Q is diagonal.
class Whitener {
 public:
  /// Returns false if Q is not positive definite (redundant correlated differences).
  bool reset(const RowsSquare& q);
  void apply(RowsMat<3>& j, RowsVec& r) const;
  void apply(RowsVec& r) const;
  /// Scales row i of the whitened system by sqrt(w_i) (IRLS weights on whitened residuals).
  bool diagonal() const { return diagonal_; }

 private:
  bool diagonal_ = true;
  RowsVec inv_sigma_;
  Eigen::LLT<RowsSquare> llt_;
};

}  // namespace rtls::models
