#include <chrono>
#include <cmath>
#include <map>
#include <utility>

#include "pace.hpp"
#include "rtls/engine/live_engine.hpp"
#include "rtls/models/kinds.hpp"
#include "rtls/nlos/link_diagnostics.hpp"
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

// Each epoch gets the diagnostics the simulator drew for its receptions (same tag, same time).
void SimSource::attach_diagnostics(const std::vector<RxDiagnostics>& diagnostics) {
  std::map<std::pair<std::string, double>, std::vector<const RxDiagnostics*>> by_epoch;
  for (const RxDiagnostics& d : diagnostics) by_epoch[{d.tag, d.t}].push_back(&d);
  for (Epoch& e : epochs_) {
    const auto it = by_epoch.find({e.tag, e.t});
    if (it == by_epoch.end()) continue;
    for (const RxDiagnostics* d : it->second) {
      const auto a = anchors_.find(d->anchor);
      if (a && e.diagnostics_of(*a) == nullptr) e.diagnostics.push_back(nlos::link_diagnostics(*d, *a));
    }
  }
}

SimSource::SimSource(const sim::Scenario& scenario, const SimSourceOptions& options, SourceSink sink)
    : options_(options), sink_(std::move(sink)) {
  sim::SimOptions so;
  so.seed = options.seed;
  so.duration = options.duration;
  sim::SimOutput out = sim::simulate(scenario, so);
  anchors_ = std::move(out.anchors);
  epochs_ = std::move(out.epochs);
  if (options.diagnostics) attach_diagnostics(out.diagnostics);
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
      // One message per measurement, as gateways that forward each reception do, with the
      // diagnostics of the anchors it involves.
      for_each_kind(e, [&](const auto& list) {
        using M = models::Model<KindOf<decltype(list)>>;
        for (const auto& m : list) {
          part.clear();
          part.add(m);
          for (const int a : M::anchors(m))
            if (const LinkDiagnostics* d = e.diagnostics_of(a)) part.diagnostics.push_back(*d);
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
