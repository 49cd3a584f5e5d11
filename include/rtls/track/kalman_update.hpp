// The measurement updates every filter shares. Covariances are updated in Joseph form,
//   P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ,
// which keeps P symmetric positive semi-definite under rounding and with a sub-optimal gain (robust
// R inflation), and then symmetrised.
#pragma once

#include "rtls/track/state.hpp"

namespace rtls::track {

/// Stacked Jacobian over the state, bounded.
using ObsMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxRows, kMaxState>;

/// S = h P hᵀ + r of a scalar row.
double innovation_variance(const TrackState& s, const StateRow& h, double r);

/// Scalar update with innovation nu and variance r (Bitcraze kalman_core style: one row at a time).
void scalar_update(TrackState& s, const StateRow& h, double nu, double r);

/// Batched update of m rows with diagonal noise r_diag. Returns false (state untouched) if S is not
/// positive definite.
bool batch_update(TrackState& s, const ObsMat& h, const RowsVec& nu, const RowsVec& r_diag);

/// Batched update with a full measurement covariance r (m ≤ 3; the KF's position fixes).
bool position_update(TrackState& s, const Vec3& z, const Mat3& r);

/// Symmetrises P and checks it is positive definite (LLT).
bool covariance_ok(const TrackState& s);

}  // namespace rtls::track
