// Fan-out of fix and alert messages to WebSocket subscribers. Publishing never waits for a client:
// each session has a bounded outbound queue and a client that cannot keep up loses messages (counted
// in dropped), not the engine's time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::serve {

class WsSubscriber {
 public:
  virtual ~WsSubscriber() = default;
  /// Whether this subscriber asked for the tag ("" = messages for everyone, e.g. alerts).
  virtual bool wants(std::string_view tag) const = 0;
  /// Queues a message; must not block.
  virtual void deliver(const std::shared_ptr<const std::string>& message) = 0;
};

class WsHub {
 public:
  void add(const std::shared_ptr<WsSubscriber>& subscriber);
  /// Sends to every live subscriber that wants the tag; prunes the closed ones.
  void publish(std::string_view tag, const std::shared_ptr<const std::string>& message);
  /// Whether some live subscriber wants the tag: before a message that costs more to render (omlox).
  bool wanted(std::string_view tag) const;
  /// Cheap check before a message is formatted at all.
  bool any() const { return count_.load(std::memory_order_relaxed) > 0; }
  int subscribers() const { return count_.load(std::memory_order_relaxed); }
  std::atomic<uint64_t> sent{0}, dropped{0};

 private:
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<WsSubscriber>> subscribers_;
  std::atomic<int> count_{0};
};

}  // namespace rtls::serve
