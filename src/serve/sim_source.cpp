#include <chrono>
#include <cmath>

#include "pace.hpp"
#include "rtls/engine/live_engine.hpp"
#include "rtls/serve/sources.hpp"
#include "rtls/sim/simulate.hpp"

namespace rtls::serve {
namespace {

bool silenced(const std::vector<Outage>& outages, const std::string& tag, double t) {
  for (const auto& o : outages)
    if (o.tag == tag && t >= o.from && t < o.to) return true;
  return false;
}

}  // namespace

SimSource::SimSource(const sim::Scenario& scenario, const SimSourceOptions& options, SourceSink sink)
    : options_(options), sink_(std::move(sink)) {
  sim::SimOptions so;
  so.seed = options.seed;
  so.duration = options.duration;
  sim::SimOutput out = sim::simulate(scenario, so);
  anchors_ = std::move(out.anchors);
  epochs_ = std::move(out.epochs);
  if (!options.report_sigma)
    for (Epoch& e : epochs_)
      for_each_kind(e, [](auto& list) {
        for (auto& m : list) m.sigma = 0.0;
      });
  thread_ = std::thread([this] { run(); });
}

SimSource::~SimSource() { stop(); }

void SimSource::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void SimSource::run() {
  const double start = engine::monotonic_now();
  const double speed = options_.speed;
  Epoch part;
  for (uint64_t cycle = 0; !stop_; ++cycle) {
    const double offset = static_cast<double>(cycle) * options_.duration;
    for (const Epoch& e : epochs_) {
      if (stop_) break;
      if (speed > 0) sleep_until(start + (offset + e.t) / speed, stop_);
      if (silenced(options_.outages, e.tag, e.t)) continue;
      const double t = options_.time_base + offset + e.t;
      auto send = [&](const Epoch& m, bool complete) {
        counters_.messages.fetch_add(1, std::memory_order_relaxed);
        if (!sink_(m, complete)) counters_.shed.fetch_add(1, std::memory_order_relaxed);
      };
      if (!options_.split) {
        part = e;
        part.t = t;
        send(part, true);
        continue;
      }
      part.tag = e.tag;
      part.t = t;
      // One message per measurement, as gateways that forward each reception do.
      for_each_kind(e, [&](const auto& list) {
        for (const auto& m : list) {
          part.clear();
          part.add(m);
          send(part, false);
        }
      });
    }
    counters_.cycles.fetch_add(1, std::memory_order_relaxed);
    if (!options_.repeat) break;
  }
  counters_.finished = true;
}

}  // namespace rtls::serve
