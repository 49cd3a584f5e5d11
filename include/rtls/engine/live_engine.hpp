// The live engine: measurements of many tags in, fixes out, on a pool of worker threads. Each tag
// belongs to one worker (a hash of its id), so a tag's epochs are assembled and filtered in arrival
// order by one thread and tags never share state; workers never lock each other.
//
//   submit(part) → bounded queue of the tag's worker → LiveAssembler (or straight through for a
//   complete epoch) → TagPipeline (one-shot solver or tracker) → FixSink::on_fix on the worker thread
//
// Back-pressure is explicit: a full queue sheds the submitted message (submit returns false) and
// counts it; nothing accepted is dropped without a counter saying why (late, duplicate, unmatched
// tag, solver failure, tracker skip).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/engine/live_assembler.hpp"
#include "rtls/engine/pipeline.hpp"

namespace rtls::engine {

/// Seconds of a monotonic clock (arrival and publication times, latency).
double monotonic_now();

/// Receives the engine's output on the worker threads: must be thread-safe and should not block.
class FixSink {
 public:
  virtual ~FixSink() = default;
  /// arrival: monotonic time the epoch's last measurement reached the server.
  virtual void on_fix(const Fix& fix, double arrival) = 0;
};

struct LiveOptions {
  int workers = 0;                ///< 0 = one per hardware thread
  size_t queue_capacity = 1 << 16;  ///< messages per worker queue (rounded up to a power of two)
  AssemblerOptions assembler;
  double expire_interval = 0.002;  ///< s, how often a worker closes epochs that waited max_wait
};

struct LiveCounters {
  uint64_t submitted = 0;  ///< messages accepted into a queue
  uint64_t shed = 0;       ///< messages refused: queue full
  uint64_t epochs = 0;     ///< epochs handed to pipelines
  uint64_t fixes = 0;
  uint64_t solve_failed = 0, rejected = 0, waiting = 0, skipped = 0;
  uint64_t unmatched = 0;  ///< epochs of a tag no pipeline matches
  AssemblerCounters assembler;
  int tags = 0;
};

class LiveEngine {
 public:
  /// The pipelines are matched to tags in order; at least one is needed (std::invalid_argument).
  LiveEngine(const AnchorSet& anchors, std::vector<PipelineSpec> pipelines, const LiveOptions& options,
             FixSink& sink);
  ~LiveEngine();  ///< stops the workers (what is still queued is processed first)
  LiveEngine(const LiveEngine&) = delete;
  LiveEngine& operator=(const LiveEngine&) = delete;

  /// Queues one message (one measurement, a partial or a complete epoch) of part.tag. Thread-safe.
  /// arrival: monotonic_now() when it was received. false = shed (counted).
  bool submit(const Epoch& part, bool complete, double arrival);
  /// Blocks until everything submitted before the call is processed and open epochs are closed.
  void drain();
  LiveCounters counters() const;
  int workers() const { return static_cast<int>(workers_.size()); }
  const AnchorSet& anchors() const { return anchors_; }
  std::span<const PipelineSpec> pipelines() const { return pipelines_; }

 private:
  class Worker;
  AnchorSet anchors_;
  std::vector<PipelineSpec> pipelines_;
  LiveOptions options_;
  FixSink& sink_;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace rtls::engine
