#include "rtls/engine/epoch_grouping.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <unordered_map>
#include <utility>

namespace rtls::engine {
namespace {

struct Pending {
  std::vector<size_t> records;  ///< indices into the input
  double t_first = 0.0;
  double t_last = 0.0;
};

struct Emitted {
  Epoch epoch;
  size_t first = 0;  ///< index of the first record, for a deterministic order of equal times
};

void add_to(Epoch& e, const io::MeasRecord& r) {
  if (const auto* m = r.range()) e.ranges.push_back(*m);
  if (const auto* m = r.tdoa()) e.tdoas.push_back(*m);
  if (const auto* m = r.aoa()) e.aoas.push_back(*m);
}

/// Makes one epoch of records[begin, end) of the pending group.
Emitted make_epoch(std::span<const io::MeasRecord> records, std::span<const size_t> group, EpochTime time) {
  Emitted out;
  out.first = group.front();
  const io::MeasRecord& first = records[group.front()];
  out.epoch.tag = first.tag;
  // Mean as first + mean offset: exact when all times are equal (window 0).
  double offset = 0.0;
  for (size_t i : group) {
    add_to(out.epoch, records[i]);
    offset += records[i].t - first.t;
  }
  out.epoch.t = time == EpochTime::kLast ? records[group.back()].t
                                         : first.t + offset / static_cast<double>(group.size());
  return out;
}

void close(std::span<const io::MeasRecord> records, Pending& p, const GroupingOptions& options,
           io::Diagnostics& diag, std::vector<Emitted>& out) {
  const size_t n = p.records.size();
  if (n == 0) return;
  const size_t max = static_cast<size_t>(kMaxMeasurements);
  const size_t parts = (n + max - 1) / max;
  if (parts > 1) {
    const io::MeasRecord& r = records[p.records.front()];
    diag.report("", r.line, io::IssueKind::kEpochSplit,
                fmt::format("tag '{}' at t = {}: {} measurements exceed {}; split into {} epochs", r.tag, r.t,
                            n, kMaxMeasurements, parts));
  }
  const std::span<const size_t> all(p.records);
  for (size_t k = 0; k < parts; ++k) {
    const size_t begin = k * n / parts;
    const size_t end = (k + 1) * n / parts;
    out.push_back(make_epoch(records, all.subspan(begin, end - begin), options.time));
  }
  p.records.clear();
}

}  // namespace

std::vector<Epoch> group_epochs(std::span<const io::MeasRecord> records, io::Diagnostics& diag,
                                const GroupingOptions& options) {
  std::unordered_map<std::string, Pending> open;
  std::vector<std::string> tag_order;  // closing order at the end must not depend on hashing
  std::vector<Emitted> emitted;
  for (size_t i = 0; i < records.size(); ++i) {
    const io::MeasRecord& r = records[i];
    auto [it, inserted] = open.try_emplace(r.tag);
    if (inserted) tag_order.push_back(r.tag);
    Pending& p = it->second;
    if (!p.records.empty()) {
      const bool next = options.window > 0.0 ? r.t - p.t_first > options.window : r.t != p.t_first;
      if (next || r.t < p.t_last) close(records, p, options, diag, emitted);
    }
    if (p.records.empty()) p.t_first = r.t;
    p.t_last = r.t;
    p.records.push_back(i);
  }
  for (const auto& tag : tag_order) close(records, open[tag], options, diag, emitted);

  std::stable_sort(emitted.begin(), emitted.end(), [](const Emitted& a, const Emitted& b) {
    return a.epoch.t < b.epoch.t || (a.epoch.t == b.epoch.t && a.first < b.first);
  });
  std::vector<Epoch> out;
  out.reserve(emitted.size());
  for (auto& e : emitted) out.push_back(std::move(e.epoch));
  return out;
}

}  // namespace rtls::engine
