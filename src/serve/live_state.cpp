#include "rtls/serve/live_state.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iterator>

#include "rtls/models/kinds.hpp"
#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/text.hpp"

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
  // Non-finite numbers are not JSON: null, as in the fix JSON.
  auto number = [&](const char* key, double v) {
    out += ',';
    out += key;
    out += ':';
    append_json_fixed(out, v, 3);
  };
  number("\"since\"", a.since);
  number("\"t\"", a.t);
  out += fmt::format(",\"floor\":{}", a.floor);
  number("\"x\"", a.p.x());
  number("\"y\"", a.p.y());
  number("\"z\"", a.p.z());
  out += ",\"message\":";
  append_json_string(out, a.message);
  out += a.active ? ",\"active\":true}" : ",\"active\":false}";
  return out;
}

LiveState::LiveState(const Site& site, const AlertOptions& alerts, double max_jump)
    : site_(site),
      options_(alerts),
      max_jump_(max_jump),
      anchor_seen_(
          std::make_unique<std::atomic<double>[]>(static_cast<size_t>(std::max(1, site.anchors.size())))),
      anchor_count_(
          std::make_unique<std::atomic<uint64_t>[]>(static_cast<size_t>(std::max(1, site.anchors.size())))) {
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

void LiveState::schedule(Stripe& s, Entry& e) {
  double due = std::numeric_limits<double>::infinity();
  // An active alert ends only with a fix; while lost is active nothing else can start.
  if (!(e.lost && e.lost->active)) {
    due = e.fix.t + options_.lost_after;
    if (!(e.no_motion && e.no_motion->active) && e.fixes > 0)
      due = std::min(due, e.still_since + options_.no_motion_after);
  }
  if (due == e.due) return;
  if (std::isfinite(e.due)) {
    auto node = s.due.extract({e.due, &e});
    if (!node.empty() && std::isfinite(due)) {
      node.value().first = due;  // reuse the node: no allocation per fix
      s.due.insert(std::move(node));
      e.due = due;
      return;
    }
  }
  if (std::isfinite(due) && !std::isnan(due)) s.due.insert({due, &e});
  e.due = std::isfinite(due) ? due : std::numeric_limits<double>::infinity();
}

void LiveState::end_alert(Stripe& s, std::optional<Alert>& slot, const std::string& tag, double now,
                          std::string message) {
  if (!(slot && slot->active)) return;
  slot->active = false;
  slot->t = now;
  slot->message =
      message.empty() ? fmt::format("{}: {} ended", printable(tag), slot->kind) : std::move(message);
  s.changes.push_back(*slot);
}

void LiveState::advance_clock(const std::string& tag, double t) {
  if (!std::isfinite(t)) return;
  const double now = site_time();
  if (now == 0.0 || std::abs(t - now) <= max_jump_) {
    atomic_max(site_time_, t);
    return;
  }
  // Far from the site clock, ahead or behind: believed when a second tag says the same, so that a
  // clock poisoned by the very first fix also recovers.
  std::lock_guard lock(clock_mutex_);
  if (!jump_tag_.empty() && jump_tag_ != tag && std::abs(t - jump_t_) <= max_jump_) {
    site_time_.store(std::max(t, jump_t_), std::memory_order_relaxed);
    jump_tag_.clear();
    return;
  }
  jump_tag_ = tag;
  jump_t_ = t;
}

bool LiveState::on_fix(const Fix& fix, int floor, double latency, double wall, double store_interval) {
  Stripe& s = stripe(fix.tag);
  bool store = true;
  advance_clock(fix.tag, fix.t);
  {
    std::lock_guard lock(s.mutex);
    Entry& e = s.tags[fix.tag];
    const double now = std::max(site_time(), fix.t);
    if (e.fixes > 0 && fix.t > e.fix.t) {
      const double inst = 1.0 / (fix.t - e.fix.t);
      e.rate = e.rate == 0.0 ? inst : 0.9 * e.rate + 0.1 * inst;
    }
    if (!e.still_center.allFinite() || (fix.p - e.still_center).norm() > options_.no_motion_radius) {
      e.still_center = fix.p;
      e.still_since = fix.t;
      end_alert(s, e.no_motion, fix.tag, now, "");
    }
    end_alert(s, e.lost, fix.tag, now, "");
    e.fix = fix;
    e.floor = floor;
    e.last_seen = wall;
    ++e.fixes;
    e.latency->record(latency);
    store = store_interval <= 0.0 || !(fix.t - e.last_stored < store_interval);
    if (store) e.last_stored = fix.t;
    schedule(s, e);
  }
  return store;
}

void LiveState::remove(const std::string& tag) {
  Stripe& s = stripe(tag);
  std::lock_guard lock(s.mutex);
  auto it = s.tags.find(tag);
  if (it == s.tags.end()) return;
  Entry& e = it->second;
  if (std::isfinite(e.due)) s.due.erase({e.due, &e});
  const std::string why = fmt::format("{}: forgotten after a long silence", printable(tag));
  end_alert(s, e.lost, tag, site_time(), why);
  end_alert(s, e.no_motion, tag, site_time(), why);
  s.tags.erase(it);
}

void LiveState::on_measurements(const Epoch& epoch, double wall) {
  const int n = site_.anchors.size();
  auto seen = [&](int i) {
    if (i < 0 || i >= n) return;
    anchor_seen_[static_cast<size_t>(i)].store(wall, std::memory_order_relaxed);
    anchor_count_[static_cast<size_t>(i)].fetch_add(1, std::memory_order_relaxed);
  };
  models::for_each_anchor(epoch, seen);
}

size_t LiveState::remove_older_than(double wall) {
  std::vector<std::string> stale;
  for (const Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (const auto& [id, e] : s.tags)
      if (e.last_seen < wall) stale.push_back(id);
  }
  for (const auto& id : stale) remove(id);
  return stale.size();
}

size_t LiveState::restore(const std::vector<StoredFix>& latest, size_t max_tags) {
  std::vector<const StoredFix*> keep;
  size_t skipped = 0;
  for (const auto& sf : latest) {
    // A history written by an older server may hold ids that today's ingest refuses.
    if (sf.fix.tag.empty() || sf.fix.tag.size() > 255 || !valid_utf8(sf.fix.tag)) {
      ++skipped;
      continue;
    }
    keep.push_back(&sf);
  }
  if (keep.size() > max_tags) {
    std::nth_element(keep.begin(), keep.begin() + static_cast<std::ptrdiff_t>(max_tags), keep.end(),
                     [](const auto* a, const auto* b) { return a->fix.t > b->fix.t; });
    skipped += keep.size() - max_tags;
    keep.resize(max_tags);
  }
  for (const StoredFix* sf : keep) {
    Stripe& s = stripe(sf->fix.tag);
    std::lock_guard lock(s.mutex);
    Entry& e = s.tags[sf->fix.tag];
    e.fix = sf->fix;
    e.floor = sf->floor;
    e.last_seen = sf->stored;
    e.still_center = sf->fix.p;
    e.still_since = sf->fix.t;
    if (std::isfinite(sf->fix.t)) atomic_max(site_time_, sf->fix.t);
    schedule(s, e);
  }
  return skipped;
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

size_t LiveState::tag_count() const {
  size_t n = 0;
  for (const Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    n += s.tags.size();
  }
  return n;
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

void LiveState::evaluate(Stripe& s, Entry& e, const std::string& id, double now,
                         std::vector<Alert>& changes) {
  const double silent = now - e.fix.t;
  const bool lost = silent >= options_.lost_after;
  if (lost && !(e.lost && e.lost->active)) {
    e.lost = Alert{
        "lost",  e.fix.tag, e.fix.t, now,
        e.fix.p, e.floor,   true,    fmt::format("{} has not reported for {:.0f} s", printable(id), silent)};
    changes.push_back(*e.lost);
    end_alert(s, e.no_motion, id, now, "");
  }
  const double still = now - e.still_since;
  if (!lost && e.fixes > 0 && still >= options_.no_motion_after && !(e.no_motion && e.no_motion->active)) {
    e.no_motion = Alert{"no_motion",   e.fix.tag,
                        e.still_since, now,
                        e.fix.p,       e.floor,
                        true,          fmt::format("{} has not moved for {:.0f} s", printable(id), still)};
    changes.push_back(*e.no_motion);
  }
}

std::vector<Alert> LiveState::evaluate_alerts() {
  const double now = site_time();
  std::vector<Alert> changes;
  last_evaluated_ = 0;
  for (Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    while (!s.due.empty() && s.due.begin()->first <= now) {
      ++last_evaluated_;
      Entry& e = *s.due.begin()->second;
      s.due.erase(s.due.begin());
      e.due = std::numeric_limits<double>::infinity();
      evaluate(s, e, e.fix.tag, now, changes);
      schedule(s, e);
      if (e.due <= now) {  // cannot happen (an alert started), but never loop on one entry
        s.due.erase({e.due, &e});
        e.due = std::numeric_limits<double>::infinity();
      }
    }
    // Ended alerts come first in the stripe's order of events: they were decided by earlier fixes.
    changes.insert(changes.end(), std::make_move_iterator(s.changes.begin()),
                   std::make_move_iterator(s.changes.end()));
    s.changes.clear();
  }
  return changes;
}

std::vector<Alert> LiveState::active_alerts() const {
  const double now = site_time();
  std::vector<Alert> out;
  for (const Stripe& s : stripes_) {
    std::lock_guard lock(s.mutex);
    for (const auto& [id, e] : s.tags) {
      if (e.no_motion && e.no_motion->active) {
        Alert a = *e.no_motion;
        a.t = now;
        a.message = fmt::format("{} has not moved for {:.0f} s", printable(id), now - e.still_since);
        out.push_back(std::move(a));
      }
      if (e.lost && e.lost->active) {
        Alert a = *e.lost;
        a.t = now;
        a.message = fmt::format("{} has not reported for {:.0f} s", printable(id), now - e.fix.t);
        out.push_back(std::move(a));
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.since > b.since; });
  return out;
}

}  // namespace rtls::serve
