#include "rtls/engine/live_assembler.hpp"

#include <algorithm>
#include <cmath>

namespace rtls::engine {

void AssemblerCounters::add(const AssemblerCounters& o) {
  parts += o.parts;
  measurements += o.measurements;
  epochs += o.epochs;
  late += o.late;
  duplicate += o.duplicate;
  out_of_order += o.out_of_order;
  invalid += o.invalid;
  full += o.full;
  complete += o.complete;
}

namespace {

bool same_range(const RangeMeas& a, const RangeMeas& b) { return a.anchor == b.anchor; }
bool same_tdoa(const TdoaMeas& a, const TdoaMeas& b) {
  return a.anchor_a == b.anchor_a && a.anchor_b == b.anchor_b;
}
bool same_aoa(const AoaMeas& a, const AoaMeas& b) { return a.sensor == b.sensor; }

template <typename T, typename Same>
int append_new(std::vector<T>& into, const std::vector<T>& from, Same same, uint64_t& duplicates) {
  int added = 0;
  for (const T& m : from) {
    const bool dup = std::any_of(into.begin(), into.end(), [&](const T& x) { return same(x, m); });
    if (dup) {
      ++duplicates;
    } else {
      into.push_back(m);
      ++added;
    }
  }
  return added;
}

}  // namespace

int LiveAssembler::open_epochs() const {
  return static_cast<int>(
      std::count_if(tags_.begin(), tags_.end(), [](const auto& kv) { return kv.second.open; }));
}

void LiveAssembler::note_complete(const std::string& tag, double t) {
  // Only tags that also send parts have state; a tag that always sends whole epochs costs one lookup.
  auto it = tags_.find(tag);
  if (it != tags_.end()) it->second.last_closed = std::max(it->second.last_closed, t);
}

void LiveAssembler::close(TagState& s, EpochSink& sink) {
  if (!s.open) return;
  s.epoch.t /= s.parts;  // the mean of the part times (see engine/epoch_grouping.hpp for why)
  s.last_closed = std::max(s.last_closed, s.epoch.t);
  ++counters_.epochs;
  sink.on_epoch(s.epoch, s.last_arrival);
  s.epoch.clear();
  s.open = false;
  s.parts = 0;
}

void LiveAssembler::add(const Epoch& part, double arrival, EpochSink& sink) {
  ++counters_.parts;
  if (!std::isfinite(part.t) || part.tag.empty()) {
    ++counters_.invalid;
    return;
  }
  auto it = tags_.find(part.tag);
  if (it == tags_.end()) it = tags_.emplace(part.tag, TagState{}).first;
  TagState& s = it->second;
  const int n = part.count();

  if (part.t < s.last_closed - 1e-12 || (s.open && part.t < s.t_first - options_.window)) {
    counters_.late += static_cast<uint64_t>(n);
    return;
  }
  if (s.open && (part.t > s.t_first + options_.window || s.epoch.count() + n > kMaxMeasurements)) {
    if (s.epoch.count() + n > kMaxMeasurements && part.t <= s.t_first + options_.window) ++counters_.full;
    close(s, sink);
  }
  if (!s.open) {
    s.open = true;
    s.epoch.tag = part.tag;
    s.epoch.t = 0.0;
    s.t_first = s.t_min = part.t;
    s.first_arrival = arrival;
    s.parts = 0;
  }
  if (part.t < s.t_min) {
    counters_.out_of_order += static_cast<uint64_t>(n);
    s.t_min = part.t;
  }
  uint64_t dups = 0;
  int added = append_new(s.epoch.ranges, part.ranges, same_range, dups);
  added += append_new(s.epoch.tdoas, part.tdoas, same_tdoa, dups);
  added += append_new(s.epoch.aoas, part.aoas, same_aoa, dups);
  counters_.duplicate += dups;
  counters_.measurements += static_cast<uint64_t>(added);
  if (added > 0) {
    s.epoch.t += part.t;
    ++s.parts;
    s.last_arrival = arrival;
  }
  if (s.parts == 0) {
    s.open = false;  // only duplicates: nothing was opened
    return;
  }
  const int n_anchors = options_.anchors;
  if (n_anchors > 0 && (static_cast<int>(s.epoch.ranges.size()) >= n_anchors ||
                        static_cast<int>(s.epoch.tdoas.size()) >= n_anchors - 1 ||
                        static_cast<int>(s.epoch.aoas.size()) >= n_anchors)) {
    ++counters_.complete;
    close(s, sink);
  }
}

void LiveAssembler::expire(double now, EpochSink& sink) {
  for (auto& [tag, s] : tags_)
    if (s.open && now - s.first_arrival >= options_.max_wait) close(s, sink);
}

void LiveAssembler::flush(EpochSink& sink) {
  for (auto& [tag, s] : tags_) close(s, sink);
}

}  // namespace rtls::engine
