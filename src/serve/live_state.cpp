#include "rtls/serve/live_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "rtls/serve/fix_json.hpp"

namespace rtls::serve {
namespace {

void atomic_max(std::atomic<double>& a, double v) {
  double cur = a.load(std::memory_order_relaxed);
  while (v > cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
  }
}

}  // namespace

std::string alert_json(const Alert& a, std::string_view site) {
  std::string out = "{\"type\":\"alert\",\"site\":";
  append_json_string(out, site);
  out += ",\"kind\":";
  append_json_string(out, a.kind);
  out += ",\"id\":";
  append_json_string(out, a.tag);
  out += fmt::format(",\"since\":{:.3f},\"t\":{:.3f},\"floor\":{},\"x\":{:.3f},\"y\":{:.3f},\"z\":{:.3f},\"message\":",
                     a.since, a.t, a.floor, a.p.x(), a.p.y(), a.p.z());
  append_json_string(out, a.message);
  out += a.active ? ",\"active\":true}" : ",\"active\":false}";
  return out;
}

LiveState::LiveState(const Site& site, const AlertOptions& alerts)
    : site_(site), options_(alerts),
      anchor_seen_(std::make_unique<std::atomic<double>[]>(static_cast<size_t>(std::max(1, site.anchors.size())))),
      anchor_count_(std::make_unique<std::atomic<uint64_t>[]>(static_cast<size_t>(std::max(1, site.anchors.size())))) {
  for (int i = 0; i < site.anchors.size(); ++i) {
    anchor_seen_[static_cast<size_t>(i)] = 0.0;
    anchor_count_[static_cast<size_t>(i)] = 0;
  }
}

LiveState::Stripe& LiveState::stripe(const std::string& tag) {
  return stripes_[std::hash<std::string>{}(tag) % kStripes];
}
const LiveState::Stripe& LiveState::stripe(const std::string& tag) const {
  return stripes_[std::hash<std::string>{}(tag) % kStripes];
}

bool LiveState::on_fix(const Fix& fix, int floor, double latency, double wall, double store_interval) {
  Stripe& s = stripe(fix.tag);
  bool store = true;
  {
    std::lock_guard lock(s.mutex);
    Entry& e = s.tags[fix.tag];
    if (e.fixes > 0 && fix.t > e.fix.t) {
      const double inst = 1.0 / (fix.t - e.fix.t);
      e.rate = e.rate == 0.0 ? inst : 0.9 * e.rate + 0.1 * inst;
    }
    if (!e.still_center.allFinite() || (fix.p - e.still_center).norm() > options_.no_motion_radius) {
      e.still_center = fix.p;
      e.still_since = fix.t;
    }
    e.fix = fix;
    e.floor = floor;
    e.last_seen = wall;
    ++e.fixes;
    e.latency->record(latency);
    store = store_interval <= 0.0 || !(fix.t - e.last_stored < store_interval);
    if (store) e.last_stored = fix.t;
  }
  if (std::isfinite(fix.t)) atomic_max(site_time_, fix.t);
  return store;
}

void LiveState::on_measurements(const Epoch& epoch, double wall) {
  const int n = site_.anchors.size();
  auto seen = [&](int i) {
    if (i < 0 || i >= n) return;
    anchor_seen_[static_cast<size_t>(i)].store(wall, std::memory_order_relaxed);
    anchor_count_[static_cast<size_t>(i)].fetch_add(1, std::memory_order_relaxed);
  };
  for (const auto& r : epoch.ranges) seen(r.anchor);
  for (const auto& d : epoch.tdoas) {
    seen(d.anchor_a);
    seen(d.anchor_b);
  }
  for (const auto& a : epoch.aoas) seen(a.sensor);
}

void LiveState::restore(const std::vector<StoredFix>& latest) {
  for (const auto& sf : latest) {
    Stripe& s = stripe(sf.fix.tag);
    std::lock_guard lock(s.mutex);
    Entry& e = s.tags[sf.fix.tag];
    e.fix = sf.fix;
    e.floor = sf.floor;
    e.last_seen = sf.stored;
    e.still_center = sf.fix.p;
    e.still_since = sf.fix.t;
    if (std::isfinite(sf.fix.t)) atomic_max(site_time_, sf.fix.t);
  }
}

TagSnapshot LiveState::snapshot(const Entry& e) {
  TagSnapshot t;
  t.fix = e.fix;
  t.floor = e.floor;
  t.last_seen = e.last_seen;
  t.rate = e.rate;
  t.fixes = e.fixes;
  t.latency_p50 = e.latency->quantile(0.5);
  t.latency_p99 = e.latency->quantile(0.99);
  t.no_motion = e.no_motion && e.no_motion->active;
  t.lost = e.lost && e.lost->active;
  return t;
}

std::vector<TagSnapshot> LiveState::tags() const {
  std::vector<TagSnapshot> out;
  for (const Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (const auto& [id, e] : s.tags) out.push_back(snapshot(e));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.fix.tag < b.fix.tag; });
  return out;
}

std::optional<TagSnapshot> LiveState::tag(const std::string& id) const {
  const Stripe& s = stripe(id);
  std::lock_guard lock(s.mutex);
  auto it = s.tags.find(id);
  if (it == s.tags.end()) return std::nullopt;
  return snapshot(it->second);
}

std::vector<AnchorSnapshot> LiveState::anchors(double wall_now) const {
  std::vector<AnchorSnapshot> out;
  for (int i = 0; i < site_.anchors.size(); ++i) {
    AnchorSnapshot a;
    a.id = site_.anchors[i].id;
    a.index = i;
    a.position = site_.anchors.position(i);
    a.floor = site_.floor_of(a.position.z());
    a.last_seen = anchor_seen_[static_cast<size_t>(i)].load(std::memory_order_relaxed);
    a.measurements = anchor_count_[static_cast<size_t>(i)].load(std::memory_order_relaxed);
    a.sync = a.last_seen == 0.0 ? "unknown" : (wall_now - a.last_seen < 5.0 ? "ok" : "stale");
    out.push_back(std::move(a));
  }
  return out;
}

std::vector<Alert> LiveState::evaluate_alerts() {
  const double now = site_time();
  std::vector<Alert> changes;
  auto update = [&](std::optional<Alert>& slot, bool condition, const char* kind, const Entry& e, double since,
                    const std::string& message) {
    if (condition && !(slot && slot->active)) {
      slot = Alert{kind, e.fix.tag, since, now, e.fix.p, e.floor, true, message};
      changes.push_back(*slot);
    } else if (!condition && slot && slot->active) {
      slot->active = false;
      slot->t = now;
      slot->message = fmt::format("{}: {} ended", e.fix.tag, kind);
      changes.push_back(*slot);
    } else if (condition && slot) {
      slot->t = now;
      slot->message = message;
    }
  };
  for (Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (auto& [id, e] : s.tags) {
      const double silent = now - e.fix.t;
      const bool lost = silent >= options_.lost_after;
      const double still = now - e.still_since;
      const bool no_motion = !lost && e.fixes > 0 && still >= options_.no_motion_after;
      update(e.lost, lost, "lost", e, e.fix.t, fmt::format("{} has not reported for {:.0f} s", id, silent));
      update(e.no_motion, no_motion, "no_motion", e, e.still_since,
             fmt::format("{} has not moved for {:.0f} s", id, still));
    }
  }
  return changes;
}

std::vector<Alert> LiveState::active_alerts() const {
  std::vector<Alert> out;
  for (const Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (const auto& [id, e] : s.tags) {
      if (e.no_motion && e.no_motion->active) out.push_back(*e.no_motion);
      if (e.lost && e.lost->active) out.push_back(*e.lost);
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.since > b.since; });
  return out;
}

}  // namespace rtls::serve
