#include "rtls/track/tracker_manager.hpp"

namespace rtls::track {

TrackOutput TrackerManager::process(const Epoch& epoch) {
  auto it = trackers_.find(epoch.tag);
  if (it == trackers_.end())
    it = trackers_.emplace(epoch.tag, std::make_unique<Tracker>(options_, anchors_)).first;
  return it->second->process(epoch);
}

Tracker* TrackerManager::find(const std::string& tag) {
  const auto it = trackers_.find(tag);
  return it == trackers_.end() ? nullptr : it->second.get();
}

const Tracker* TrackerManager::find(const std::string& tag) const {
  const auto it = trackers_.find(tag);
  return it == trackers_.end() ? nullptr : it->second.get();
}

TrackCounters TrackerManager::totals() const {
  TrackCounters s;
  for (const auto& [tag, t] : trackers_) {
    const TrackCounters& c = t->counters();
    s.epochs += c.epochs;
    s.fixes += c.fixes;
    s.waiting += c.waiting;
    s.backwards += c.backwards;
    s.duplicate_epochs += c.duplicate_epochs;
    s.duplicate_rows += c.duplicate_rows;
    s.reinit_outage += c.reinit_outage;
    s.reinit_divergence += c.reinit_divergence;
    s.rows += c.rows;
    s.accepted += c.accepted;
    s.gated += c.gated;
    s.impossible += c.impossible;
    s.downweighted += c.downweighted;
    s.coasted += c.coasted;
    s.gate_open += c.gate_open;
    s.unconfirmed += c.unconfirmed;
    s.rejected_starts += c.rejected_starts;
  }
  return s;
}

}  // namespace rtls::track
