#include "rtls/ranging/blink_assembly.hpp"

#include <algorithm>
#include <cmath>

namespace rtls::ranging {

BlinkAssembler::BlinkAssembler(const BlinkAssemblyOptions& options)
    : options_(options),
      slots_(static_cast<size_t>(std::max(1, options.capacity))),
      closed_(static_cast<size_t>(std::max(1, options.recent))) {}

int BlinkAssembler::open_blinks() const {
  return static_cast<int>(std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.open; }));
}

int BlinkAssembler::oldest_open() const {
  int best = -1;
  for (size_t i = 0; i < slots_.size(); ++i)
    if (slots_[i].open &&
        (best < 0 || slots_[i].blink.t_first < slots_[static_cast<size_t>(best)].blink.t_first))
      best = static_cast<int>(i);
  return best;
}

bool BlinkAssembler::recently_closed(const Arrival& a) const {
  for (const Closed& c : closed_)
    if (c.tag == a.tag && c.seq == a.seq && std::abs(a.t - c.t_first) <= options_.window) return true;
  return false;
}

void BlinkAssembler::remember(const AssembledBlink& b) {
  closed_[closed_next_] = {b.tag, b.seq, b.t_first};
  closed_next_ = (closed_next_ + 1) % closed_.size();
}

bool BlinkAssembler::insert(const Arrival& a) {
  if (a.tag < 0 || a.anchor < 0 || !std::isfinite(a.t)) {
    ++stats_.invalid;
    return true;
  }
  // An open blink with this key?
  int free_slot = -1;
  for (size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    if (!s.open) {
      if (free_slot < 0) free_slot = static_cast<int>(i);
      continue;
    }
    AssembledBlink& b = s.blink;
    if (b.tag != a.tag || b.seq != a.seq) continue;
    ++stats_.arrivals;
    if (std::abs(a.t - b.t_first) > options_.window) {
      ++stats_.outside_window;
    } else if (b.find(a.anchor) >= 0) {
      ++stats_.duplicates;
    } else if (b.count >= kMaxBlinkArrivals) {
      ++stats_.overflow;
    } else {
      b.anchors[static_cast<size_t>(b.count)] = a.anchor;
      b.times[static_cast<size_t>(b.count)] = a.t;
      ++b.count;
      b.t_first = std::min(b.t_first, a.t);
      now_ = std::max(now_, a.t);
    }
    return true;
  }
  // A new blink, unless the arrival belongs to one that has already closed.
  if (a.t < now_ - options_.window - options_.hold || recently_closed(a)) {
    ++stats_.arrivals;
    ++stats_.late;
    return true;
  }
  if (free_slot < 0) return false;
  ++stats_.arrivals;
  Slot& s = slots_[static_cast<size_t>(free_slot)];
  s.open = true;
  s.blink.tag = a.tag;
  s.blink.seq = a.seq;
  s.blink.t_first = a.t;
  s.blink.count = 1;
  s.blink.anchors[0] = a.anchor;
  s.blink.times[0] = a.t;
  now_ = std::max(now_, a.t);
  return true;
}

}  // namespace rtls::ranging
