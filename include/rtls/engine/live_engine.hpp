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
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/engine/live_assembler.hpp"
#include "rtls/engine/pipeline.hpp"
#include "rtls/engine/time_guard.hpp"

namespace rtls::engine {

/// Seconds of a monotonic clock (arrival and publication times, latency).
double monotonic_now();

/// Receives the engine's output on the worker threads: must be thread-safe and should not block.
class FixSink {
 public:
  virtual ~FixSink() = default;
  /// arrival: monotonic time the epoch's last measurement reached the server.
  virtual void on_fix(const Fix& fix, double arrival) = 0;
  /// The engine forgot the tag (idle for tag_timeout): drop what is kept of it.
  virtual void on_evicted(const std::string& tag) { (void)tag; }
  /// An epoch gave no fix: `event` says which stage stopped it, `why` the solver's or tracker's reason
  /// ("too_few_measurements", ...), so that a tag that never gets a fix can be shown with its cause.
  virtual void on_unsolved(const std::string& tag, double t, PipelineEvent event, const char* why,
                           int measurements) {
    (void)tag, (void)t, (void)event, (void)why, (void)measurements;
  }
};

struct LiveOptions {
  int workers = 0;                  ///< 0 = one per hardware thread
  size_t queue_capacity = 1 << 16;  ///< messages per worker queue (rounded up to a power of two)
  AssemblerOptions assembler;
  double expire_interval = 0.002;  ///< s, how often a worker closes epochs that waited max_wait
  /// Tags held at once. A message of a new tag beyond it is refused and counted (tag_limit): a flood
  /// of spoofed ids then cannot push out the tags that are really there.
  size_t max_tags = 10000;
  double tag_timeout = 3600.0;  ///< s of wall time without a message before a tag is forgotten
  TimeGuardOptions time;        ///< time plausibility per tag (engine/time_guard.hpp)
  /// One-time notices, e.g. that a pipeline with an NLOS model receives measurements without
  /// diagnostics and so runs without NLOS identification. Called on a worker thread; may be empty.
  std::function<void(const std::string&)> notice;
};

/// What the channel stages of the pipelines with an NLOS model did (engine/channel_stage.hpp).
struct NlosCounters {
  uint64_t judged = 0, nlos = 0, mp = 0;  ///< measurements classified, and judged NLOS / multipath
  uint64_t down_weighted = 0, excluded = 0, corrected = 0;
  uint64_t without_diagnostics = 0;  ///< links that came without diagnostics (left alone)
  uint64_t unreadable = 0;           ///< diagnostics the model could not use (a feature missing or invalid)
  std::string first_unreadable;      ///< e.g. "tag T1 anchor A3 t=1.5: feature fp_ampl1 is missing"
  uint64_t fixes_mitigated = 0;      ///< fixes with the nlos flag
};

struct LiveCounters {
  uint64_t submitted = 0;  ///< messages accepted into a queue
  uint64_t shed = 0;       ///< messages refused: queue full
  uint64_t epochs = 0;     ///< epochs handed to pipelines
  uint64_t fixes = 0;
  uint64_t solve_failed = 0, rejected = 0, waiting = 0, skipped = 0;
  uint64_t delayed = 0;           ///< fixes of lagged pipelines held for smoothing right now (a gauge)
  uint64_t unmatched = 0;         ///< epochs of a tag no pipeline matches
  uint64_t tag_limit = 0;         ///< messages refused: a new tag while max_tags are held
  uint64_t evicted = 0;           ///< tags forgotten after tag_timeout
  uint64_t implausible = 0;       ///< messages dropped: time jumped beyond time.max_jump
  uint64_t time_reanchored = 0;   ///< tags whose clock moved to a confirmed new timeline
  uint64_t duplicate_epochs = 0;  ///< complete epochs dropped: same time as the tag's last one
  uint64_t backwards = 0;         ///< complete epochs dropped: older than the tag's last one
  uint64_t worker_errors = 0;     ///< messages whose processing threw (caught, counted, skipped)
  AssemblerCounters assembler;
  NlosCounters nlos;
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
  std::atomic<size_t> held_tags_{0};              // admitted and not yet evicted, over all workers
  std::unique_ptr<std::atomic<bool>[]> noticed_;  // per pipeline: the no-diagnostics notice was given
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace rtls::engine
