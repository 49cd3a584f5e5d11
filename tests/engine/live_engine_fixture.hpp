// What the LiveEngine test files share: a five-anchor box, a sink that keeps every fix, a one-shot pipeline.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "rtls/engine/live_engine.hpp"

namespace rtls::engine::live_test {

inline AnchorSet box_anchors() {
  return AnchorSet({{"A0", {0, 0, 0.5}},
                    {"A1", {10, 0, 2.5}},
                    {"A2", {10, 10, 0.5}},
                    {"A3", {0, 10, 2.5}},
                    {"A4", {5, 5, 4.0}}});
}

struct Recorder : FixSink {
  std::mutex mutex;
  std::map<std::string, std::vector<Fix>> fixes;
  void on_fix(const Fix& fix, double) override {
    std::lock_guard lock(mutex);
    fixes[fix.tag].push_back(fix);
  }
};

/// Gauss-Newton on every epoch, no filter.
inline PipelineSpec one_shot() {
  PipelineSpec p;
  p.solver = Method::kGn;
  p.filter.reset();
  return p;
}

}  // namespace rtls::engine::live_test
