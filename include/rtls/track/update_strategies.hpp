// The four ways a tracker updates its state with one epoch, as free functions over the state, the
// rows and the judge (row_judge.hpp); the Tracker picks one by its options. Each fills UpdateStats.
//   EKF sequential  scalar rows one after another, each linearised at the current state
//   EKF batch       all rows at once at the prior; iterations > 1 re-linearise (iterated EKF)
//   UKF             sigma-point statistics of all rows, one update
//   KF              the epoch's one-shot fix as a position measurement
#pragma once

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/track/observation.hpp"
#include "rtls/track/row_judge.hpp"
#include "rtls/track/state.hpp"
#include "rtls/track/ukf.hpp"

namespace rtls::track {

void update_ekf_sequential(TrackState& s, const ObsList& rows, const AnchorSet& anchors, double dt,
                           const RowJudge& judge, UpdateStats& st);
void update_ekf_batch(TrackState& s, const ObsList& rows, const AnchorSet& anchors, int iterations, double dt,
                      const RowJudge& judge, UpdateStats& st);
void update_ukf(TrackState& s, const ObsList& rows, const AnchorSet& anchors, const UkfParams& params,
                double dt, const RowJudge& judge, UpdateStats& st);
void update_kf(TrackState& s, const Epoch& epoch, const AnchorSet& anchors, Method pre_method,
               const SolveOptions& solve_options, double dt, const RowJudge& judge, UpdateStats& st);

}  // namespace rtls::track
