// Fixed-lag smoothing for a live track: each fix is given out `lag` seconds late, smoothed by RTS
// (rts_smoother.hpp) over the steps recorded up to then, so that it has the gain of that much future
// without waiting for the end of the log. lag → ∞ is the offline smoother; lag = 0 is the filter.
// The window holds lag × fix rate steps; each push that releases a step runs one backward pass over it.
#pragma once

#include <deque>
#include <vector>

#include "rtls/track/rts_smoother.hpp"

namespace rtls::track {

class FixedLagSmoother {
 public:
  explicit FixedLagSmoother(double lag) : lag_(lag) {}

  /// The step of a new fix at time t. The steps now at least `lag` older than t are smoothed over the
  /// window and appended to `ready` (oldest first), then dropped.
  void push(double t, const SmootherStep& step, const MotionModel& m, const TrackState& shape,
            std::vector<SmoothedState>& ready);
  /// Every step still held, smoothed over what there is (the end of a log).
  void flush(const MotionModel& m, const TrackState& shape, std::vector<SmoothedState>& ready);
  size_t held() const { return times_.size(); }
  double lag() const { return lag_; }

 private:
  void release(size_t count, const MotionModel& m, const TrackState& shape,
               std::vector<SmoothedState>& ready);

  double lag_;
  std::deque<double> times_;
  std::deque<SmootherStep> steps_;
  std::vector<SmootherStep> window_;  // contiguous copy for rts_smooth (keeps its capacity)
  std::vector<SmoothedState> smoothed_;
};

}  // namespace rtls::track
