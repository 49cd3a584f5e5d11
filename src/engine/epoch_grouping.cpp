#include "rtls/engine/epoch_grouping.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace rtls::engine {
namespace {

void add_to(Epoch& e, const io::MeasRecord& r) { e.add(r.meas); }

/// One epoch of the records [begin, end).
Epoch make_epoch(std::span<const io::MeasRecord> group, EpochTime time) {
  Epoch e;
  const io::MeasRecord& first = group.front();
  e.tag = first.tag;
  // Mean as first + mean offset: exact when all times are equal (window 0).
  double offset = 0.0;
  for (const auto& r : group) {
    add_to(e, r);
    offset += r.t - first.t;
  }
  e.t = time == EpochTime::kLast ? group.back().t : first.t + offset / static_cast<double>(group.size());
  return e;
}

}  // namespace

EpochGrouper::EpochGrouper(io::Diagnostics& diag, const GroupingOptions& options, Sink sink,
                           std::string source)
    : diag_(diag), options_(options), sink_(std::move(sink)), source_(std::move(source)) {}

size_t EpochGrouper::held() const { return held_records_ + closed_.size(); }

void EpochGrouper::close(Pending& p) {
  const size_t n = p.records.size();
  if (n == 0) return;
  if (options_.time_ordered) by_first_.erase({p.t_first, p.first});
  const size_t max = static_cast<size_t>(kMaxMeasurements);
  const size_t parts = (n + max - 1) / max;
  if (parts > 1) {
    const io::MeasRecord& r = p.records.front();
    diag_.report(source_, r.line, io::IssueKind::kEpochSplit,
                 fmt::format("tag '{}' at t = {}: {} measurements exceed {}; split into {} epochs",
                             io::excerpt(r.tag), r.t, n, kMaxMeasurements, parts));
  }
  const std::span<const io::MeasRecord> all(p.records);
  for (size_t k = 0; k < parts; ++k) {
    const size_t begin = k * n / parts;
    const size_t end = (k + 1) * n / parts;
    closed_.push_back({make_epoch(all.subspan(begin, end - begin), options_.time), p.ordinals[begin]});
    std::push_heap(closed_.begin(), closed_.end(), std::greater<>{});
  }
  held_records_ -= n;
  p.records.clear();
  p.ordinals.clear();
}

// Time order across tags: an open epoch that the latest time has passed can get no more records.
void EpochGrouper::close_complete() {
  while (!by_first_.empty()) {
    const double t_first = by_first_.begin()->first.first;
    const bool complete = options_.window > 0.0 ? latest_ - t_first > options_.window : latest_ > t_first;
    if (!complete) break;
    close(open_.at(by_first_.begin()->second));
  }
}

// Passes on, in order, the complete epochs earlier than `horizon` (all of them at the end).
void EpochGrouper::release(double horizon, bool all) {
  while (!closed_.empty() && (all || closed_.front().epoch.t < horizon)) {
    std::pop_heap(closed_.begin(), closed_.end(), std::greater<>{});
    Epoch e = std::move(closed_.back().epoch);
    closed_.pop_back();
    sink_(std::move(e));
  }
}

void EpochGrouper::add(const io::MeasRecord& r) {
  const size_t ordinal = ordinal_++;
  auto [it, inserted] = open_.try_emplace(r.tag);
  if (inserted) tag_order_.push_back(r.tag);
  Pending& p = it->second;
  if (options_.time_ordered && r.t < latest_ && !p.warned) {
    p.warned = true;  // once per tag: a file sorted by tag would otherwise warn on every line
    diag_.report(source_, r.line, io::IssueKind::kOutOfOrder,
                 fmt::format("t = {} of tag '{}' is before t = {} already read: the file is not in time "
                             "order, so this tag's fixes may come out of order (reported once per tag)",
                             r.t, io::excerpt(r.tag), latest_));
  }
  if (!p.records.empty()) {
    const bool next = options_.window > 0.0 ? r.t - p.t_first > options_.window : r.t != p.t_first;
    if (next || r.t < p.t_last) close(p);
  }
  if (p.records.empty()) {
    p.t_first = r.t;
    p.first = ordinal;
    if (options_.time_ordered) by_first_.emplace(std::pair{p.t_first, p.first}, r.tag);
  }
  p.t_last = r.t;
  p.records.push_back(r);
  p.ordinals.push_back(ordinal);
  ++held_records_;
  if (options_.time_ordered && r.t > latest_) {
    latest_ = r.t;
    close_complete();
  }
  if (options_.time_ordered) {
    // No record still to come makes an epoch earlier than both the latest time and every open epoch.
    const double horizon = by_first_.empty() ? latest_ : std::min(latest_, by_first_.begin()->first.first);
    release(horizon);
  }
}

void EpochGrouper::finish() {
  for (const auto& tag : tag_order_) close(open_[tag]);
  release(0.0, true);
}

std::vector<Epoch> group_epochs(std::span<const io::MeasRecord> records, io::Diagnostics& diag,
                                const GroupingOptions& options) {
  std::vector<Epoch> out;
  GroupingOptions batch = options;
  batch.time_ordered = false;
  EpochGrouper grouper(diag, batch, [&](Epoch&& e) { out.push_back(std::move(e)); });
  for (const auto& r : records) grouper.add(r);
  grouper.finish();
  return out;
}

}  // namespace rtls::engine
