#include <chrono>

#include "pace.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/engine/live_engine.hpp"
#include "rtls/io/diagnostics.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/serve/sources.hpp"

namespace rtls::serve {

ReplaySource::ReplaySource(const std::filesystem::path& file, const AnchorSet& anchors,
                           const ReplayOptions& options, SourceSink sink)
    : options_(options), sink_(std::move(sink)) {
  io::Diagnostics diag;
  std::optional<io::Format> format;
  if (!options.format.empty()) {
    format = io::format_from_name(options.format);
    if (!format) throw std::invalid_argument("replay: unknown format '" + options.format + "'");
  }
  const auto records = io::read_measurements(file, anchors, diag, format);
  engine::GroupingOptions g;
  g.window = options.window;
  epochs_ = engine::group_epochs(records, diag, g);
  if (diag.errors() > 0) report_ = diag.summary();
  thread_ = std::thread([this] { run(); });
}

ReplaySource::~ReplaySource() { stop(); }

void ReplaySource::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ReplaySource::run() {
  const double start = engine::monotonic_now();
  const double t0 = epochs_.empty() ? 0.0 : epochs_.front().t;
  for (const Epoch& e : epochs_) {
    if (stop_) break;
    if (options_.speed > 0) {
      sleep_until(start + (e.t - t0) / options_.speed, stop_);
    }
    counters_.messages.fetch_add(1, std::memory_order_relaxed);
    if (!sink_(e, true)) counters_.shed.fetch_add(1, std::memory_order_relaxed);
  }
  counters_.cycles = 1;
  counters_.finished = true;
}

}  // namespace rtls::serve
