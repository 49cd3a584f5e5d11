// When a track is lost and must restart from a one-shot fix: the decisions of the tracker's life
// cycle in one place (Bitcraze's supervisor keeps bounds and resets apart from the updates too).
#pragma once

#include <cstdint>

#include "rtls/track/divergence.hpp"
#include "rtls/track/kalman_update.hpp"
#include "rtls/track/state.hpp"

namespace rtls::track {

enum class Restart : uint8_t {
  kNone,
  kOutage,      ///< before the update: no epoch for longer than max_gap
  kGateOpened,  ///< the gate opened in this update (most rows disagreed for a while)
  kDiverged,    ///< the covariance is no longer positive definite, or the NIS window says divergence
  kRejected,    ///< the epochs after a (re)start contradicted it (ConfirmOptions)
};

/// Before the update: an epoch after a gap longer than max_gap restarts the track.
inline Restart before_update(const TrackState& s, double t, double max_gap) {
  return s.initialised && t - s.t > max_gap ? Restart::kOutage : Restart::kNone;
}

/// After the update. The gate opening means a manoeuvre the motion model could not follow, an outage
/// or a long NLOS spell: restart where reinit_on_gate_open allows it, else let the open gate re-converge.
inline Restart after_update(bool gate_opened, bool reinit_on_gate_open, const TrackState& s,
                            const DivergenceMonitor& monitor, const DivergenceOptions& o) {
  if (gate_opened && reinit_on_gate_open) return Restart::kGateOpened;
  if (!covariance_ok(s) || monitor.diverged(o)) return Restart::kDiverged;
  return Restart::kNone;
}

}  // namespace rtls::track
