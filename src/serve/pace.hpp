// Pacing of the in-process sources (internal).
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "rtls/engine/live_engine.hpp"

namespace rtls::serve {

/// Sleeps until monotonic time `due` in steps of at most 50 ms, so that a stop request is honoured.
inline void sleep_until(double due, const std::atomic<bool>& stop) {
  for (;;) {
    const double left = due - engine::monotonic_now();
    if (left <= 0.0 || stop) return;
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(left, 0.05)));
  }
}

}  // namespace rtls::serve
