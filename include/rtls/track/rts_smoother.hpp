// Fixed-interval Rauch–Tung–Striebel smoothing of a recorded track, for offline processing (`rtls track
// --smooth`): every fix is re-estimated from the whole log, past and future, instead of the past only.
//
//   C_k  = P_k|k F_{k+1}ᵀ P_{k+1|k}⁻¹
//   x_k|N = x_k|k + C_k (x_{k+1|N} − x_{k+1|k}),   P_k|N = P_k|k + C_k (P_{k+1|N} − P_{k+1|k}) C_kᵀ
//
// For a linear-Gaussian model this is the exact batch (all-data) estimate; for the EKF/UKF it reuses
// their linearisations. A restart of the track (re-initialisation) starts a new segment: nothing is
// smoothed across it, because the filter itself declared the old state unrelated.
#pragma once

#include <span>
#include <vector>

#include "rtls/track/motion_model.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

/// What the filter knew at one fix: the prediction (over dt from the previous fix) and the update.
struct SmootherStep {
  double dt = 0.0;
  StateVec x_pred, x_upd;
  StateMat p_pred, p_upd;
  bool restart = false;  ///< (re-)initialised here: the first step of a segment
};

struct SmoothedState {
  StateVec x;
  StateMat P;
};

/// Smooths the steps of one track (in time order) into out (same length). `shape` supplies the state
/// layout (dims, bias block) the steps were recorded with.
void rts_smooth(std::span<const SmootherStep> steps, const MotionModel& m, const TrackState& shape,
                std::vector<SmoothedState>& out);

}  // namespace rtls::track
