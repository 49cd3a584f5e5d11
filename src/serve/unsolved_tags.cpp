#include "rtls/serve/unsolved_tags.hpp"

#include <algorithm>

namespace rtls::serve {

void UnsolvedTags::on_unsolved(const std::string& tag, double t, std::string_view stage,
                               std::string_view reason, int measurements, double wall) {
  std::lock_guard lock(mutex_);
  auto it = tags_.find(tag);
  if (it == tags_.end()) {
    if (tags_.size() >= max_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    it = tags_.emplace(tag, UnsolvedTag{}).first;
    it->second.id = tag;
    size_.store(tags_.size(), std::memory_order_relaxed);
  }
  UnsolvedTag& u = it->second;
  ++u.epochs;
  u.stage = stage;
  u.reason = reason;
  u.measurements = measurements;
  u.t = t;
  u.last_seen = wall;
}

void UnsolvedTags::clear(const std::string& tag) {
  // Every fix passes here: while nothing is unsolved (the normal case) it costs one atomic load.
  if (size_.load(std::memory_order_relaxed) == 0) return;
  std::lock_guard lock(mutex_);
  if (tags_.erase(tag) > 0) size_.store(tags_.size(), std::memory_order_relaxed);
}

std::vector<UnsolvedTag> UnsolvedTags::worst(size_t max) const {
  std::vector<UnsolvedTag> out;
  {
    std::lock_guard lock(mutex_);
    out.reserve(tags_.size());
    for (const auto& [id, u] : tags_) out.push_back(u);
  }
  const auto order = [](const UnsolvedTag& a, const UnsolvedTag& b) {
    return a.epochs != b.epochs ? a.epochs > b.epochs : a.id < b.id;
  };
  if (out.size() > max) {
    std::partial_sort(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(max), out.end(), order);
    out.resize(max);
  } else {
    std::sort(out.begin(), out.end(), order);
  }
  return out;
}

}  // namespace rtls::serve
