#include "rtls/engine/tracking.hpp"

#include <fmt/format.h>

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

TrackingStats track_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors,
                           const track::TrackerOptions& options,
                           const std::function<void(const Fix&)>& on_fix,
                           const std::function<void(const TrackSkip&)>& on_skip) {
  track::TrackerManager manager(options, anchors);
  for (const Epoch& e : epochs) {
    const track::TrackOutput out = manager.process(e);
    if (out.event == track::TrackEvent::kFix) {
      if (on_fix) on_fix(out.fix);
    } else if (on_skip) {
      on_skip({e.t, e.tag, out.event, out.message});
    }
  }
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
