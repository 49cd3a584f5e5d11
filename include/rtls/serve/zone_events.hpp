// Which zones every tag is in, and the enter / exit / dwell events between fixes (docs/server.md
// §Zones). The zone set is edited at run time (REST, on the I/O thread) while the engine's workers
// read it: readers take an immutable snapshot (a shared_ptr copy under a short lock), and an edit
// publishes a new one. Per-tag state sits in striped locks as in LiveState, so workers rarely meet.
//
// The rule, decided at each fix, in fix time:
//   enter  the fix is inside the zone (Zone::contains, the closed rule) and the tag was not in it;
//   exit   exit_fixes consecutive fixes each more than exit_margin m from the zone (Zone::distance).
//          A fix inside or within the margin resets the count, so a tag standing on the edge with
//          noise of a few decimetres neither leaves nor re-enters (no flapping);
//   dwell  once per stay, at the first fix at least `dwell` s after the enter (zones with dwell > 0).
// A tag that goes lost (the lost alert) leaves its zones with exit events of reason "lost" at the
// alert's time and last position; it re-enters with its next fix inside. A deleted zone sends
// exits of reason "deleted"; a replaced zone (PUT of an existing name) keeps its tags, which then
// follow the rule against the new shape. Fixes with a non-finite position change nothing.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "rtls/core/fix.hpp"
#include "rtls/serve/zone.hpp"

namespace rtls::serve {

enum class ZoneEventKind { kEnter, kExit, kDwell };
const char* zone_event_name(ZoneEventKind kind);  ///< "enter", "exit", "dwell"

struct ZoneEvent {
  ZoneEventKind kind = ZoneEventKind::kEnter;
  std::string tag, zone;
  double t = 0.0;         ///< site time (fix time) of the event, s
  Vec3 p = Vec3::Zero();  ///< the position that decided it (for "lost": the last one)
  int floor = -1;         ///< the floor of p
  double since = 0.0;     ///< fix time of the enter that began this stay (= t for an enter)
  std::string reason;     ///< exit only: "left", "lost" or "deleted"
};
/// {"type":"zone_event","event","site","tag","zone","t","since","duration","position":[x,y,z],
///  "floor","reason","instance"}; reason is null except for exits.
std::string zone_event_json(const ZoneEvent& event, std::string_view site, std::string_view instance);

class ZoneTracker {
 public:
  /// One published version of the zone set. ids survive a replacement of a zone by name.
  struct Set {
    std::vector<Zone> zones;
    std::vector<uint64_t> ids;
    std::vector<Eigen::AlignedBox2d> reach;  ///< each polygon's box grown by exit_margin: the cheap test
  };
  /// What one fix did: the zones the tag is in afterwards (names owned by `set`) and its events.
  /// Reused by the caller from fix to fix, so that a fix without events allocates nothing.
  struct Update {
    std::shared_ptr<const Set> set;
    std::vector<std::string_view> inside;
    std::vector<ZoneEvent> events;
  };

  ZoneTracker(std::vector<Zone> zones, const ZoneHysteresis& hysteresis);

  std::shared_ptr<const Set> zones() const;
  /// Adds the zone, or replaces the one of the same name (its tags stay in it). Returns true if
  /// it was added; std::length_error beyond kMaxZones.
  bool put(Zone zone);
  /// Deletes a zone; its tags get exit events (reason "deleted") at site time `now`. false if unknown.
  bool remove(const std::string& name, double now, std::vector<ZoneEvent>& events);

  void on_fix(const Fix& fix, int floor, Update& out);
  /// The lost alert of `tag` whose last fix was at `last_fix_t`: exits of reason "lost" at `now`,
  /// unless a newer fix has come meanwhile (the alert and the fix race between threads).
  void on_lost(const std::string& tag, double last_fix_t, double now, std::vector<ZoneEvent>& events);
  void forget(const std::string& tag);  ///< the engine evicted the tag: no events
  /// Names of the zones the tag is in, in zone order (REST's fixes).
  std::vector<std::string> zones_of(const std::string& tag) const;
  const ZoneHysteresis& hysteresis() const { return hysteresis_; }

 private:
  struct Stay {
    uint64_t zone = 0;
    double since = 0.0;
    int outside = 0;  ///< consecutive fixes beyond the margin
    bool dwelt = false;
  };
  struct TagState {
    std::vector<Stay> stays;
    double last_t = 0.0;
    Vec3 last_p = Vec3::Zero();
    int last_floor = -1;
  };
  struct Stripe {
    mutable std::mutex mutex;
    std::unordered_map<std::string, TagState> tags;  // only tags in at least one zone
  };
  static constexpr size_t kStripes = 16;
  Stripe& stripe(const std::string& tag);
  const Stripe& stripe(const std::string& tag) const;
  void publish(std::vector<Zone> zones, std::vector<uint64_t> ids);  // set_mutex_ held

  ZoneHysteresis hysteresis_;
  mutable std::mutex set_mutex_;
  std::shared_ptr<const Set> set_;
  uint64_t next_id_ = 1;
  std::array<Stripe, kStripes> stripes_;
};

}  // namespace rtls::serve
