// Many tags at once: one Tracker per tag, created at the tag's first epoch. The same code runs on a
// tag (one entry) and on a server (as many as there are tags); tags never share state.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "rtls/track/tracker.hpp"

namespace rtls::track {

class TrackerManager {
 public:
  TrackerManager(const TrackerOptions& options, const AnchorSet& anchors)
      : options_(options), anchors_(anchors) {}
  TrackOutput process(const Epoch& epoch);
  int tags() const { return static_cast<int>(trackers_.size()); }
  const Tracker* find(const std::string& tag) const;
  Tracker* find(const std::string& tag);
  /// Calls f(tag, tracker) for every tag, in tag order.
  template <class F>
  void for_each(F&& f) const {
    for (const auto& [tag, t] : trackers_) f(tag, *t);
  }
  /// Counters summed over every tag.
  TrackCounters totals() const;

 private:
  TrackerOptions options_;
  const AnchorSet& anchors_;
  std::map<std::string, std::unique_ptr<Tracker>, std::less<>> trackers_;
};

}  // namespace rtls::track
