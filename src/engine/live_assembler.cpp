#include "rtls/engine/live_assembler.hpp"

#include <algorithm>
#include <cmath>

#include "rtls/models/kinds.hpp"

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

// A measurement of a kind the epoch already holds for the same anchors (same pair, same sensor) is a
// duplicate: the first one counts.
template <typename T>
int append_new(std::vector<T>& into, const std::vector<T>& from, uint64_t& duplicates) {
  using M = models::Model<T>;
  int added = 0;
  for (const T& m : from) {
    const bool dup =
        std::any_of(into.begin(), into.end(), [&](const T& x) { return M::anchors(x) == M::anchors(m); });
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
  int added = 0;
  for_each_kind(s.epoch, part, [&](auto& into, const auto& from) { added += append_new(into, from, dups); });
  counters_.duplicate += dups;
  counters_.measurements += static_cast<uint64_t>(added);
  if (added > 0) {
    // Diagnostics travel with the parts; the first record of an anchor's link counts, as for
    // measurements.
    for (const LinkDiagnostics& d : part.diagnostics)
      if (s.epoch.diagnostics_of(d.anchor) == nullptr) s.epoch.diagnostics.push_back(d);
    s.epoch.t += part.t;
    ++s.parts;
    s.last_arrival = arrival;
  }
  if (s.parts == 0) {
    s.open = false;  // only duplicates: nothing was opened
    return;
  }
  const int n_anchors = options_.anchors;
  // Complete when one kind has a measurement for every anchor (every pair against a reference for a
  // kind of two anchors: n − 1); a kind without anchors (a height) never completes an epoch alone.
  bool complete = false;
  for_each_kind(s.epoch, [&](const auto& list) {
    constexpr int kAnchors = models::Model<KindOf<decltype(list)>>::kAnchors;
    if (kAnchors > 0 && static_cast<int>(list.size()) >= n_anchors - (kAnchors - 1)) complete = true;
  });
  if (n_anchors > 0 && complete) {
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
