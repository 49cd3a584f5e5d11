#include "rtls/track/fixed_lag_smoother.hpp"

namespace rtls::track {

void FixedLagSmoother::push(double t, const SmootherStep& step, const MotionModel& m, const TrackState& shape,
                            std::vector<SmoothedState>& ready) {
  times_.push_back(t);
  steps_.push_back(step);
  size_t due = 0;
  while (due < times_.size() && times_[due] <= t - lag_) ++due;
  if (due > 0) release(due, m, shape, ready);
}

void FixedLagSmoother::flush(const MotionModel& m, const TrackState& shape,
                             std::vector<SmoothedState>& ready) {
  if (!steps_.empty()) release(steps_.size(), m, shape, ready);
}

void FixedLagSmoother::release(size_t count, const MotionModel& m, const TrackState& shape,
                               std::vector<SmoothedState>& ready) {
  // The backward pass from the newest step: what the oldest `count` are smoothed with is the window.
  window_.assign(steps_.begin(), steps_.end());
  rts_smooth(window_, m, shape, smoothed_);
  for (size_t k = 0; k < count; ++k) {
    ready.push_back(smoothed_[k]);
    times_.pop_front();
    steps_.pop_front();
  }
}

}  // namespace rtls::track
