#include "rtls/engine/lag_window.hpp"

namespace rtls::engine {

LagWindow::LagWindow(const track::TrackerOptions& options)
    : motion_(options.motion_model()), smoother_(options.smooth_lag) {}

void LagWindow::emit(const track::TrackState& shape, std::vector<Fix>& out) {
  view_ = shape;
  for (const track::SmoothedState& st : ready_) {
    Fix f = std::move(fixes_.front());
    fixes_.pop_front();
    view_.x = st.x;
    view_.P = st.P;
    f.p = view_.position();
    f.cov = view_.position_cov() + honest_.front();
    honest_.pop_front();
    f.flags |= fix_flag::kSmoothed;
    out.push_back(std::move(f));
  }
  ready_.clear();
}

void LagWindow::push(const Fix& fix, track::Tracker& tracker, std::vector<Fix>& out) {
  steps_.clear();
  tracker.move_steps(steps_);              // one step per fix
  if (steps_.empty()) out.push_back(fix);  // nothing to smooth it with
  const Mat3 extra = fix.cov - tracker.state().position_cov();
  for (const track::SmootherStep& step : steps_) {
    fixes_.push_back(fix);
    honest_.push_back(extra.allFinite() ? extra : Mat3::Zero());
    smoother_.push(fix.t, step, motion_, tracker.state(), ready_);
  }
  emit(tracker.state(), out);
}

void LagWindow::flush(const track::Tracker& tracker, std::vector<Fix>& out) {
  smoother_.flush(motion_, tracker.state(), ready_);
  emit(tracker.state(), out);
}

}  // namespace rtls::engine
