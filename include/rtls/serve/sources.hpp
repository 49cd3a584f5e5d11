// Live sources that feed a server from inside the process: the simulator (the built-in demo) and the
// replay of a recorded measurement file. Each runs on its own thread, paces its messages by their
// measurement times (speed = simulated or recorded seconds per wall second; 0 = as fast as possible)
// and hands them to a callback that returns false when the message was shed.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/sim/scenario.hpp"

namespace rtls::serve {

/// part: the message; complete: it is a whole epoch (no assembly needed).
using SourceSink = std::function<bool(const Epoch& part, bool complete)>;

struct SourceCounters {
  std::atomic<uint64_t> messages{0}, shed{0}, cycles{0};
  std::atomic<bool> finished{false};
};

/// A silent interval of one tag in every cycle of the demo (the "lost tag" case).
struct Outage {
  std::string tag;
  double from = 0.0, to = 0.0;  ///< s of simulated time within a cycle
};

struct SimSourceOptions {
  double speed = 1.0;
  double duration = 600.0;  ///< s simulated per cycle; the cycle then repeats with later times
  uint64_t seed = 1;
  double time_base = 0.0;  ///< added to simulated times (the demo uses the unix time at start)
  bool split = true;       ///< send every measurement on its own, as anchors would (exercises assembly)
  std::vector<Outage> outages;
  bool repeat = true;
  /// Send the simulator's per-measurement sigma. Off, the pipeline's noise model applies, as for
  /// anchors that report none (the simulated sigma knows nothing of the NLOS excess).
  bool report_sigma = true;
  /// Send the simulator's receive diagnostics with each measurement (Epoch::diagnostics), as radios
  /// that report their registers do: what a pipeline's NLOS model reads.
  bool diagnostics = true;
};

/// Simulates the scenario once (deterministic for the seed) and plays it out, cycle after cycle.
class SimSource {
 public:
  SimSource(const sim::Scenario& scenario, const SimSourceOptions& options, SourceSink sink);
  ~SimSource();
  void stop();
  const AnchorSet& anchors() const { return anchors_; }
  const SourceCounters& counters() const { return counters_; }

 private:
  void attach_diagnostics(const std::vector<RxDiagnostics>& diagnostics);
  void run();
  SimSourceOptions options_;
  SourceSink sink_;
  AnchorSet anchors_;
  std::vector<Epoch> epochs_;
  SourceCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

struct ReplayOptions {
  double speed = 1.0;   ///< 0 = as fast as possible
  double window = 0.0;  ///< epoch grouping window of the file (engine/epoch_grouping.hpp)
  std::string format;   ///< empty = detected from the header (io/importers.hpp)
};

/// Reads a measurement file (any format `rtls solve` reads) against the site's anchors, groups it
/// into epochs and plays them out once; bad records are reported through `diagnostics` as by the CLI.
class ReplaySource {
 public:
  ReplaySource(const std::filesystem::path& file, const AnchorSet& anchors, const ReplayOptions& options,
               SourceSink sink);
  ~ReplaySource();
  void stop();
  const SourceCounters& counters() const { return counters_; }
  size_t epochs() const { return epochs_.size(); }
  const std::string& report() const { return report_; }  ///< what the reader said (skipped records)

 private:
  void run();
  ReplayOptions options_;
  SourceSink sink_;
  std::vector<Epoch> epochs_;
  std::string report_;
  SourceCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace rtls::serve
