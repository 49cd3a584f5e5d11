// One tag's fixes waiting for their fixed-lag smoothed state (track/fixed_lag_smoother.hpp): each fix
// goes in with the steps its tracker recorded, and comes out `lag` seconds later with the smoothed
// position and covariance and the smoothed flag (everything else — method, anchors, residual, flags,
// NLOS judgements — is what the filter said when it made the fix). What the fix's covariance held
// beyond the filter's P (track/honest_covariance.hpp) is added to the smoothed P as well. `rtls track --lag`
// and the live pipelines (`smooth_lag` of a pipeline in the server config) both run their tags through one.
#pragma once

#include <deque>
#include <vector>

#include "rtls/core/fix.hpp"
#include "rtls/track/fixed_lag_smoother.hpp"
#include "rtls/track/tracker.hpp"

namespace rtls::engine {

class LagWindow {
 public:
  /// options.smooth_lag > 0; the tracker must record steps (options.record_steps).
  explicit LagWindow(const track::TrackerOptions& options);
  /// The fix the tracker just made: appends to `out` the fixes now ready, oldest first (none while the
  /// window fills; the fix itself at once when the tracker recorded no step for it).
  void push(const Fix& fix, track::Tracker& tracker, std::vector<Fix>& out);
  /// Every fix still held, smoothed over what there is (end of a log, a drain, a forgotten tag).
  void flush(const track::Tracker& tracker, std::vector<Fix>& out);
  size_t held() const { return fixes_.size(); }

 private:
  void emit(const track::TrackState& shape, std::vector<Fix>& out);

  track::MotionModel motion_;
  track::FixedLagSmoother smoother_;
  std::deque<Fix> fixes_;    // one per step the smoother holds, oldest first
  std::deque<Mat3> honest_;  // each fix's covariance minus the filter's P at the time
  std::vector<track::SmootherStep> steps_;
  std::vector<track::SmoothedState> ready_;
  track::TrackState view_;  // reads positions through the tag's state layout
};

}  // namespace rtls::engine
