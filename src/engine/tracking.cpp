#include "rtls/engine/tracking.hpp"

#include <fmt/format.h>

#include <map>
#include <vector>

#include "rtls/track/tracker_manager.hpp"

namespace rtls::engine {

std::string TrackingStats::summary() const {
  const auto& c = totals;
  return fmt::format(
      "{} epochs of {} tag(s) -> {} fixes ({} coasted, {} with the gate open); rows {} accepted {} gated {} "
      "down-weighted {} impossible {}; re-initialised {} after an outage, {} after a divergence; skipped {} "
      "before initialisation, {} going back in time, {} duplicated ({} duplicated rows)",
      c.epochs, tags, c.fixes, c.coasted, c.gate_open, c.rows, c.accepted, c.gated, c.downweighted,
      c.impossible, c.reinit_outage, c.reinit_divergence, c.waiting, c.backwards, c.duplicate_epochs,
      c.duplicate_rows);
}

namespace {

// Replaces each held fix's position and covariance by the tag's smoothed state, step k for the
// tag's k-th fix (the tracker records one step per fix).
void smooth_held(const track::TrackerManager& manager, const track::TrackerOptions& options,
                 std::vector<Fix>& held, const std::function<void(const Fix&)>& on_fix) {
  struct Smoothed {
    std::vector<track::SmoothedState> states;
    size_t next = 0;
    track::TrackState view;  // the tag's state layout (dims, fixed z) to read positions through
  };
  std::map<std::string, Smoothed, std::less<>> smoothed;
  const track::MotionModel motion = options.motion_model();
  manager.for_each([&](const std::string& tag, const track::Tracker& t) {
    Smoothed& s = smoothed[tag];
    s.view = t.state();
    track::rts_smooth(t.steps(), motion, t.state(), s.states);
  });
  for (Fix& f : held) {
    auto it = smoothed.find(f.tag);
    if (it != smoothed.end() && it->second.next < it->second.states.size()) {
      Smoothed& s = it->second;
      const track::SmoothedState& st = s.states[s.next++];
      s.view.x = st.x;
      s.view.P = st.P;
      f.p = s.view.position();
      f.cov = s.view.position_cov();
      f.flags |= fix_flag::kSmoothed;
    }
    if (on_fix) on_fix(f);
  }
}

}  // namespace

TrackingStats track_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors,
                           const track::TrackerOptions& options,
                           const std::function<void(const Fix&)>& on_fix,
                           const std::function<void(const TrackSkip&)>& on_skip) {
  track::TrackerManager manager(options, anchors);
  std::vector<Fix> held;  // smoothing: every fix, in the order made
  for (const Epoch& e : epochs) {
    const track::TrackOutput out = manager.process(e);
    if (out.event == track::TrackEvent::kFix) {
      if (options.record_steps)
        held.push_back(out.fix);
      else if (on_fix)
        on_fix(out.fix);
    } else if (on_skip) {
      on_skip({e.t, e.tag, out.event, out.message});
    }
  }
  if (options.record_steps) smooth_held(manager, options, held, on_fix);
  TrackingStats s;
  s.tags = manager.tags();
  s.totals = manager.totals();
  manager.for_each([&](const std::string& tag, const track::Tracker& t) {
    const track::TrackState& st = t.state();
    if (st.n_bias == 0) return;
    std::vector<double> b(static_cast<size_t>(st.n_bias));
    for (int i = 0; i < st.n_bias; ++i) b[static_cast<size_t>(i)] = st.x(st.bias_at + i);
    s.anchor_biases.emplace_back(tag, std::move(b));
  });
  return s;
}

}  // namespace rtls::engine
