#include "rtls/serve/zone_events.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

#include "rtls/serve/text.hpp"

namespace rtls::serve {

const char* zone_event_name(ZoneEventKind kind) {
  switch (kind) {
    case ZoneEventKind::kEnter:
      return "enter";
    case ZoneEventKind::kExit:
      return "exit";
    case ZoneEventKind::kDwell:
      return "dwell";
  }
  return "?";
}

std::string zone_event_json(const ZoneEvent& e, std::string_view site, std::string_view instance) {
  std::string out = "{\"type\":\"zone_event\",\"event\":";
  append_json_string(out, zone_event_name(e.kind));
  out += ",\"site\":";
  append_json_string(out, site);
  out += ",\"tag\":";
  append_json_string(out, e.tag);
  out += ",\"zone\":";
  append_json_string(out, e.zone);
  out += ",\"t\":";
  append_json_fixed(out, e.t, 6);
  out += ",\"since\":";
  append_json_fixed(out, e.since, 6);
  out += ",\"duration\":";
  append_json_fixed(out, e.t - e.since, 3);
  out += ",\"position\":[";
  for (int k = 0; k < 3; ++k) {
    if (k) out += ',';
    append_json_fixed(out, e.p[k], 4);
  }
  out += fmt::format("],\"floor\":{},\"reason\":", e.floor);
  if (e.reason.empty()) {
    out += "null";
  } else {
    append_json_string(out, e.reason);
  }
  out += ",\"instance\":";
  append_json_string(out, instance);
  out += '}';
  return out;
}

ZoneTracker::ZoneTracker(std::vector<Zone> zones, const ZoneHysteresis& hysteresis)
    : hysteresis_(hysteresis) {
  if (zones.size() > kMaxZones) throw std::length_error(fmt::format("at most {} zones", kMaxZones));
  std::vector<uint64_t> ids;
  for (size_t i = 0; i < zones.size(); ++i) ids.push_back(next_id_++);
  std::lock_guard lock(set_mutex_);
  publish(std::move(zones), std::move(ids));
}

ZoneTracker::Stripe& ZoneTracker::stripe(const std::string& tag) {
  return stripes_[std::hash<std::string>{}(tag) % kStripes];
}
const ZoneTracker::Stripe& ZoneTracker::stripe(const std::string& tag) const {
  return stripes_[std::hash<std::string>{}(tag) % kStripes];
}

void ZoneTracker::publish(std::vector<Zone> zones, std::vector<uint64_t> ids) {
  auto set = std::make_shared<Set>();
  for (const Zone& z : zones) {
    Eigen::AlignedBox2d box;
    for (const Vec2& v : z.polygon) box.extend(v);
    box.min().array() -= hysteresis_.exit_margin;
    box.max().array() += hysteresis_.exit_margin;
    set->reach.push_back(box);
  }
  set->zones = std::move(zones);
  set->ids = std::move(ids);
  set_ = std::move(set);
}

std::shared_ptr<const ZoneTracker::Set> ZoneTracker::zones() const {
  std::lock_guard lock(set_mutex_);
  return set_;
}

bool ZoneTracker::put(Zone zone) {
  std::lock_guard lock(set_mutex_);
  std::vector<Zone> zones = set_->zones;
  std::vector<uint64_t> ids = set_->ids;
  const auto it =
      std::find_if(zones.begin(), zones.end(), [&](const Zone& z) { return z.name == zone.name; });
  const bool added = it == zones.end();
  if (added) {
    if (zones.size() >= kMaxZones) throw std::length_error(fmt::format("at most {} zones", kMaxZones));
    zones.push_back(std::move(zone));
    ids.push_back(next_id_++);
  } else {
    *it = std::move(zone);
  }
  publish(std::move(zones), std::move(ids));
  return added;
}

bool ZoneTracker::remove(const std::string& name, double now, std::vector<ZoneEvent>& events) {
  uint64_t id = 0;
  {
    std::lock_guard lock(set_mutex_);
    std::vector<Zone> zones = set_->zones;
    std::vector<uint64_t> ids = set_->ids;
    const auto it = std::find_if(zones.begin(), zones.end(), [&](const Zone& z) { return z.name == name; });
    if (it == zones.end()) return false;
    const auto k = static_cast<size_t>(it - zones.begin());
    id = ids[k];
    zones.erase(it);
    ids.erase(ids.begin() + static_cast<std::ptrdiff_t>(k));
    publish(std::move(zones), std::move(ids));
  }
  // A worker holding the old snapshot may still add a stay of this zone; the next fix of that tag
  // drops it, since its id is in no set any more.
  for (Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (auto it = s.tags.begin(); it != s.tags.end();) {
      TagState& st = it->second;
      for (const Stay& stay : st.stays)
        if (stay.zone == id)
          events.push_back(
              {ZoneEventKind::kExit, it->first, name, now, st.last_p, st.last_floor, stay.since, "deleted"});
      std::erase_if(st.stays, [&](const Stay& stay) { return stay.zone == id; });
      it = st.stays.empty() ? s.tags.erase(it) : std::next(it);
    }
  }
  return true;
}

void ZoneTracker::on_fix(const Fix& fix, int floor, Update& out) {
  out.set = zones();
  out.inside.clear();
  out.events.clear();
  const Set& set = *out.set;
  Stripe& s = stripe(fix.tag);
  std::lock_guard lock(s.mutex);
  auto found = s.tags.find(fix.tag);
  TagState* st = found == s.tags.end() ? nullptr : &found->second;
  if (set.zones.empty() && !st) return;
  const bool finite = fix.p.allFinite();
  const Vec2 xy = fix.p.head<2>();
  auto event = [&](ZoneEventKind kind, const Zone& z, double since, const char* reason) {
    out.events.push_back({kind, fix.tag, z.name, fix.t, fix.p, floor, since, reason});
  };
  for (size_t k = 0; k < set.zones.size(); ++k) {
    const Zone& z = set.zones[k];
    Stay* stay = nullptr;
    if (st)
      for (Stay& c : st->stays)
        if (c.zone == set.ids[k]) stay = &c;
    if (!finite) {
      if (stay) out.inside.push_back(z.name);
      continue;
    }
    // Beyond the grown box the fix is neither inside nor within the margin: no polygon test at all.
    const bool near = set.reach[k].contains(xy);
    const bool in = near && z.contains(fix.p);
    if (!stay) {
      if (!in) continue;
      if (!st) {
        st = &s.tags[fix.tag];
        found = s.tags.find(fix.tag);
      }
      st->stays.push_back({set.ids[k], fix.t, 0, false});
      stay = &st->stays.back();
      event(ZoneEventKind::kEnter, z, fix.t, "");
    } else if (in || (near && z.distance(fix.p) <= hysteresis_.exit_margin)) {
      stay->outside = 0;
    } else if (++stay->outside >= hysteresis_.exit_fixes) {
      event(ZoneEventKind::kExit, z, stay->since, "left");
      stay->zone = 0;  // erased below, after the loop (pointers into stays stay valid until then)
      continue;
    }
    if (z.dwell > 0 && !stay->dwelt && fix.t - stay->since >= z.dwell) {
      stay->dwelt = true;
      event(ZoneEventKind::kDwell, z, stay->since, "");
    }
    out.inside.push_back(z.name);
  }
  if (!st) return;
  // Stays of zones deleted since (id 0 = exited now, or an id no longer in the set) go silently:
  // remove() has already sent their exits.
  std::erase_if(st->stays, [&](const Stay& c) {
    return c.zone == 0 || std::find(set.ids.begin(), set.ids.end(), c.zone) == set.ids.end();
  });
  if (finite) {
    st->last_t = fix.t;
    st->last_p = fix.p;
    st->last_floor = floor;
  }
  if (st->stays.empty()) s.tags.erase(found);
}

void ZoneTracker::on_lost(const std::string& tag, double last_fix_t, double now,
                          std::vector<ZoneEvent>& events) {
  const auto set = zones();
  Stripe& s = stripe(tag);
  std::lock_guard lock(s.mutex);
  const auto it = s.tags.find(tag);
  if (it == s.tags.end() || it->second.last_t > last_fix_t) return;
  const TagState& st = it->second;
  for (size_t k = 0; k < set->zones.size(); ++k)
    for (const Stay& stay : st.stays)
      if (stay.zone == set->ids[k])
        events.push_back({ZoneEventKind::kExit, tag, set->zones[k].name, now, st.last_p, st.last_floor,
                          stay.since, "lost"});
  s.tags.erase(it);
}

void ZoneTracker::forget(const std::string& tag) {
  Stripe& s = stripe(tag);
  std::lock_guard lock(s.mutex);
  s.tags.erase(tag);
}

std::vector<std::string> ZoneTracker::zones_of(const std::string& tag) const {
  const auto set = zones();
  std::vector<std::string> out;
  const Stripe& s = stripe(tag);
  std::lock_guard lock(s.mutex);
  const auto it = s.tags.find(tag);
  if (it == s.tags.end()) return out;
  for (size_t k = 0; k < set->zones.size(); ++k)
    for (const Stay& stay : it->second.stays)
      if (stay.zone == set->ids[k]) out.push_back(set->zones[k].name);
  return out;
}

}  // namespace rtls::serve
