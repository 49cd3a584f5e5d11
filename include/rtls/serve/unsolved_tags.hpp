// Tags whose measurements arrive but give no fix: too few anchors in range, a degenerate layout, a
// residual above max_residual, a tracker still waiting. Such a tag has no position to show, so
// without this list it appears nowhere but in the engine's totals; /api/health `unsolved` names
// each with the stage that stopped it, the reason and how many epochs it has been so, until its
// next fix.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace rtls::serve {

struct UnsolvedTag {
  std::string id;
  uint64_t epochs = 0;     ///< epochs without a fix since the tag's last fix (or since first heard)
  std::string stage;       ///< the latest one's: "solve_failed", "rejected", "waiting", "skipped"
  std::string reason;      ///< and its reason ("too_few_measurements", "residual above max_residual", ...)
  int measurements = 0;    ///< in the latest unsolved epoch
  double t = 0.0;          ///< its time (the tag's clock)
  double last_seen = 0.0;  ///< unix time
};

class UnsolvedTags {
 public:
  /// At most this many tags are held (new ones beyond it are counted in dropped()).
  explicit UnsolvedTags(size_t max_tags = 10000) : max_(max_tags) {}

  void on_unsolved(const std::string& tag, double t, std::string_view stage, std::string_view reason,
                   int measurements, double wall);
  /// The tag got a fix (or was forgotten): it leaves the list. Lock-free while the list is empty.
  void clear(const std::string& tag);
  /// The `max` tags with the most unsolved epochs, then by id.
  std::vector<UnsolvedTag> worst(size_t max) const;
  size_t size() const { return size_.load(std::memory_order_relaxed); }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::string, UnsolvedTag> tags_;
  std::atomic<size_t> size_{0};
  std::atomic<uint64_t> dropped_{0};
  size_t max_;
};

}  // namespace rtls::serve
