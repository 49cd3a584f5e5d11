#include "rtls/serve/ws_hub.hpp"

#include <algorithm>

namespace rtls::serve {

void WsHub::add(const std::shared_ptr<WsSubscriber>& subscriber) {
  std::lock_guard lock(mutex_);
  subscribers_.push_back(subscriber);
  count_.store(static_cast<int>(subscribers_.size()), std::memory_order_relaxed);
}

void WsHub::publish(std::string_view tag, const std::shared_ptr<const std::string>& message) {
  std::lock_guard lock(mutex_);
  bool pruned = false;
  for (auto& w : subscribers_) {
    auto s = w.lock();
    if (!s) {
      pruned = true;
      continue;
    }
    if (s->wants(tag)) s->deliver(message);
  }
  if (pruned) {
    std::erase_if(subscribers_, [](const auto& w) { return w.expired(); });
    count_.store(static_cast<int>(subscribers_.size()), std::memory_order_relaxed);
  }
}

bool WsHub::wanted(std::string_view tag) const {
  std::lock_guard lock(mutex_);
  for (const auto& w : subscribers_)
    if (const auto s = w.lock(); s && s->wants(tag)) return true;
  return false;
}

}  // namespace rtls::serve
