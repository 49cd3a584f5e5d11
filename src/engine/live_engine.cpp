#include "rtls/engine/live_engine.hpp"

#include <fmt/format.h>

#include <bit>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <unordered_map>

namespace rtls::engine {

double monotonic_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {
struct Counter {
  std::atomic<uint64_t> v{0};
  void inc() { v.fetch_add(1, std::memory_order_relaxed); }
  void dec() { v.fetch_sub(1, std::memory_order_relaxed); }
  void add(int n) {
    if (n > 0) v.fetch_add(static_cast<uint64_t>(n), std::memory_order_relaxed);
  }
  uint64_t get() const { return v.load(std::memory_order_relaxed); }
};
}  // namespace

// One worker: a ring of reusable slots (their Epoch vectors keep their capacity, so a steady stream
// does not allocate), the assembler and the pipelines of its tags.
class LiveEngine::Worker final : public EpochSink {
 public:
  Worker(LiveEngine& engine, size_t capacity)
      : engine_(engine),
        assembler_(engine.options_.assembler),
        slots_(std::bit_ceil(capacity)),
        mask_(slots_.size() - 1),
        thread_([this] { run(); }) {}

  ~Worker() override {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

  bool submit(const Epoch& part, bool complete, double arrival) {
    std::unique_lock lock(mutex_);
    if (tail_ - head_ >= slots_.size()) {
      shed_.inc();
      return false;
    }
    if (!admit(part.tag, arrival)) {
      tag_limit_.inc();
      return false;
    }
    Slot& s = slots_[tail_ & mask_];
    s.epoch.t = part.t;
    s.epoch.tag = part.tag;
    // assign() reuses the slot's capacity: no allocation once the ring has warmed up.
    for_each_kind(s.epoch, part, [](auto& into, const auto& from) { into.assign(from.begin(), from.end()); });
    s.epoch.diagnostics.assign(part.diagnostics.begin(), part.diagnostics.end());
    s.complete = complete;
    s.arrival = arrival;
    ++tail_;
    submitted_.inc();
    const bool wake = sleeping_;
    lock.unlock();
    if (wake) cv_.notify_one();
    return true;
  }

  void drain() {
    std::unique_lock lock(mutex_);
    const uint64_t want = ++drain_requested_;
    cv_.notify_all();
    done_cv_.wait(lock, [&] { return drained_ >= want; });
  }

  void snapshot(LiveCounters& c) const {
    c.submitted += submitted_.get();
    c.shed += shed_.get();
    c.epochs += epochs_.get();
    c.fixes += fixes_.get();
    c.solve_failed += solve_failed_.get();
    c.rejected += rejected_.get();
    c.waiting += waiting_.get();
    c.delayed += delayed_.get();
    c.skipped += skipped_.get();
    c.unmatched += unmatched_.get();
    c.tag_limit += tag_limit_.get();
    c.evicted += evicted_.get();
    c.implausible += implausible_.get();
    c.time_reanchored += reanchored_.get();
    c.duplicate_epochs += duplicate_epochs_.get();
    c.backwards += backwards_.get();
    c.worker_errors += worker_errors_.get();
    NlosCounters& n = c.nlos;
    n.judged += judged_.get();
    n.nlos += nlos_.get();
    n.mp += mp_.get();
    n.down_weighted += down_weighted_.get();
    n.excluded += excluded_.get();
    n.corrected += corrected_.get();
    n.without_diagnostics += without_diagnostics_.get();
    n.unreadable += unreadable_.get();
    n.fixes_mitigated += fixes_mitigated_.get();
    std::lock_guard lock(stats_mutex_);
    if (n.first_unreadable.empty()) n.first_unreadable = first_unreadable_;
    c.assembler.add(assembler_stats_);
    c.tags += tags_;
  }

  void on_epoch(const Epoch& epoch, double arrival) override {
    epochs_.inc();
    TagPipeline* p = record_of(epoch.tag).pipeline.get();
    if (p == nullptr) {
      unmatched_.inc();
      return;
    }
    const char* why = "";
    const PipelineEvent event = p->process(epoch, fix_, why);
    if (const ChannelStage* c = p->channel()) count_channel(*p, *c, epoch);
    // A lagged pipeline's fix of this epoch entered its window whether or not older ones came out.
    if (p->lag() > 0 && (event == PipelineEvent::kFix || event == PipelineEvent::kDelayed)) delayed_.inc();
    switch (event) {
      case PipelineEvent::kFix:
        emit_all(*p, arrival);
        break;
      case PipelineEvent::kDelayed:
        break;
      case PipelineEvent::kSolveFailed:
        solve_failed_.inc();
        break;
      case PipelineEvent::kRejected:
        rejected_.inc();
        break;
      case PipelineEvent::kWaiting:
        waiting_.inc();
        break;
      case PipelineEvent::kSkipped:
        skipped_.inc();
        break;
    }
    if (event != PipelineEvent::kFix && event != PipelineEvent::kDelayed)
      engine_.sink_.on_unsolved(epoch.tag, epoch.t, event, why, epoch.count());
  }

 private:
  // fix_ and every further fix the pipeline released; a lagged pipeline's released fixes leave the
  // delayed gauge (one fix in, one out, once its window is full).
  void emit_all(TagPipeline& p, double arrival) {
    do {
      fixes_.inc();
      if (p.lag() > 0) delayed_.dec();
      if (fix_.flags & fix_flag::kNlos) fixes_mitigated_.inc();
      engine_.sink_.on_fix(fix_, arrival);
    } while (p.next_ready(fix_));
  }

  // Lagged pipelines give out what they hold (a drain, the end, a tag forgotten).
  void flush_lagged(double arrival) {
    for (auto& [tag, r] : records_)
      if (r.pipeline && r.pipeline->flush() && r.pipeline->next_ready(fix_)) emit_all(*r.pipeline, arrival);
  }

  void count_channel(const TagPipeline& p, const ChannelStage& c, const Epoch& epoch) {
    const nlos::MitigationSummary& s = c.last();
    judged_.add(s.judged);
    nlos_.add(s.nlos);
    mp_.add(s.mp);
    down_weighted_.add(s.down_weighted);
    excluded_.add(s.excluded);
    corrected_.add(s.corrected);
    without_diagnostics_.add(c.last_without_diagnostics());
    if (c.last_unreadable() > 0) {
      unreadable_.add(c.last_unreadable());
      std::lock_guard lock(stats_mutex_);
      if (first_unreadable_.empty()) first_unreadable_ = c.totals().first_unreadable;
    }
    // Said once per pipeline: its model has nothing to read, so it solves without identification.
    if (c.last_without_diagnostics() > 0 && epoch.diagnostics.empty() && engine_.options_.notice) {
      const size_t k = static_cast<size_t>(&p.spec() - engine_.pipelines_.data());
      if (k < engine_.pipelines_.size() && !engine_.noticed_[k].exchange(true))
        engine_.options_.notice(fmt::format(
            "pipeline '{}': tag {} sends measurements without receive diagnostics; they are solved "
            "without NLOS identification (model {})",
            p.spec().name, epoch.tag, p.spec().nlos.model_path.empty() ? "given" : p.spec().nlos.model_path));
    }
  }

  struct Slot {
    Epoch epoch;
    bool complete = false;
    double arrival = 0.0;
  };

  // What a worker keeps of one tag. A tag no pipeline matches keeps a null pipeline (so it is
  // matched once), and its time line all the same.
  struct TagRecord {
    std::unique_ptr<TagPipeline> pipeline;
    bool matched = false;
    TimeLine time;
    double last_complete = -std::numeric_limits<double>::infinity();
  };

  // Under mutex_: a known tag is always admitted; a new one only while the engine holds fewer than
  // max_tags. The arrival time kept here drives eviction.
  bool admit(const std::string& tag, double arrival) {
    auto it = admitted_.find(tag);
    if (it != admitted_.end()) {
      it->second = arrival;
      return true;
    }
    std::atomic<size_t>& held = engine_.held_tags_;
    size_t n = held.load(std::memory_order_relaxed);
    do {
      if (n >= engine_.options_.max_tags) return false;
    } while (!held.compare_exchange_weak(n, n + 1, std::memory_order_relaxed));
    admitted_.emplace(tag, arrival);
    return true;
  }

  TagRecord& record_of(const std::string& tag) {
    TagRecord& r = records_[tag];
    if (!r.matched) {
      r.matched = true;
      const int k = match_pipeline(engine_.pipelines_, tag);
      if (k >= 0)
        r.pipeline =
            std::make_unique<TagPipeline>(engine_.pipelines_[static_cast<size_t>(k)], engine_.anchors_);
    }
    return r;
  }

  void forget(const std::string& tag) {
    assembler_.forget(tag);
    auto it = records_.find(tag);
    if (it == records_.end()) return;
    if (TagPipeline* p = it->second.pipeline.get(); p != nullptr && p->flush() && p->next_ready(fix_))
      emit_all(*p, monotonic_now());
    records_.erase(it);
  }

  // Tags silent for tag_timeout are forgotten, here and by the sink.
  size_t evict_idle(double now) {
    std::vector<std::string> idle;
    {
      std::lock_guard lock(mutex_);
      for (auto it = admitted_.begin(); it != admitted_.end();) {
        if (now - it->second >= engine_.options_.tag_timeout) {
          idle.push_back(it->first);
          it = admitted_.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (const auto& tag : idle) {
      forget(tag);
      engine_.held_tags_.fetch_sub(1, std::memory_order_relaxed);
      evicted_.inc();
      engine_.sink_.on_evicted(tag);
    }
    return idle.size();
  }

  void process(Slot& s) {
    TagRecord& r = record_of(s.epoch.tag);
    switch (check_time(r.time, s.epoch.t, engine_.options_.time)) {
      case TimeVerdict::kOk:
        break;
      case TimeVerdict::kImplausible:
        implausible_.inc();
        return;
      case TimeVerdict::kReanchored: {
        reanchored_.inc();
        const TimeLine line = r.time;
        forget(s.epoch.tag);  // the open epoch and the filter belong to the old timeline
        record_of(s.epoch.tag).time = line;
        break;
      }
    }
    if (s.complete) {
      TagRecord& rec = record_of(s.epoch.tag);
      if (s.epoch.t == rec.last_complete) {
        duplicate_epochs_.inc();
        return;
      }
      if (s.epoch.t < rec.last_complete) {
        backwards_.inc();
        return;
      }
      rec.last_complete = s.epoch.t;
      assembler_.note_complete(s.epoch.tag, s.epoch.t);
      on_epoch(s.epoch, s.arrival);
    } else {
      assembler_.add(s.epoch, s.arrival, *this);
    }
  }

  // A message whose processing throws (a bug, or memory running out) is skipped and counted; the
  // worker and every other tag go on.
  void process_guarded(Slot& s) {
    try {
      process(s);
    } catch (...) {
      worker_errors_.inc();
    }
  }

  void publish_stats() {
    std::lock_guard lock(stats_mutex_);
    assembler_stats_ = assembler_.counters();
    tags_ = static_cast<int>(records_.size());
  }

  void run() {
    const double interval = engine_.options_.expire_interval;
    double last_expire = monotonic_now();
    double last_evict = last_expire;
    for (;;) {
      uint64_t head = 0, n = 0, drain_target = 0;
      bool stop = false;
      {
        std::unique_lock lock(mutex_);
        if (tail_ == head_ && !stop_ && drain_requested_ == drained_) {
          sleeping_ = true;
          cv_.wait_for(lock, std::chrono::duration<double>(interval));
          sleeping_ = false;
        }
        head = head_;
        n = tail_ - head_;
        stop = stop_;
        drain_target = drain_requested_;
      }
      for (uint64_t i = 0; i < n; ++i) process_guarded(slots_[(head + i) & mask_]);
      const double now = monotonic_now();
      if (now - last_expire >= interval) {
        assembler_.expire(now, *this);
        last_expire = now;
      }
      if (now - last_evict >= std::min(1.0, engine_.options_.tag_timeout / 4)) {
        if (evict_idle(now) > 0) publish_stats();  // `tags` follows evictions without new traffic
        last_evict = now;
      }
      bool drained_now = false;
      {
        std::lock_guard lock(mutex_);
        head_ += n;
        if (drain_target > drained_) drained_now = true;  // all that preceded the request is done
      }
      if (drained_now) {
        assembler_.flush(*this);
        flush_lagged(monotonic_now());
        publish_stats();
        {
          std::lock_guard lock(mutex_);
          drained_ = drain_target;
        }
        done_cv_.notify_all();
      } else if (n > 0) {
        publish_stats();
      }
      if (stop && n == 0) {
        assembler_.flush(*this);
        flush_lagged(monotonic_now());
        publish_stats();
        return;
      }
    }
  }

  LiveEngine& engine_;
  LiveAssembler assembler_;
  std::unordered_map<std::string, TagRecord> records_;  // worker thread only
  std::unordered_map<std::string, double> admitted_;    // under mutex_: tag → last arrival
  Fix fix_;

  mutable std::mutex mutex_;
  std::condition_variable cv_, done_cv_;
  std::vector<Slot> slots_;
  size_t mask_;
  uint64_t head_ = 0, tail_ = 0;
  uint64_t drain_requested_ = 0, drained_ = 0;
  bool stop_ = false, sleeping_ = false;

  Counter submitted_, shed_, epochs_, fixes_, solve_failed_, rejected_, waiting_, skipped_, unmatched_;
  Counter delayed_;
  Counter tag_limit_, evicted_, implausible_, reanchored_, duplicate_epochs_, backwards_, worker_errors_;
  Counter judged_, nlos_, mp_, down_weighted_, excluded_, corrected_, without_diagnostics_, unreadable_;
  Counter fixes_mitigated_;
  mutable std::mutex stats_mutex_;
  std::string first_unreadable_;
  AssemblerCounters assembler_stats_;
  int tags_ = 0;

  std::thread thread_;  // last: starts after every other member is constructed
};

LiveEngine::LiveEngine(const AnchorSet& anchors, std::vector<PipelineSpec> pipelines,
                       const LiveOptions& options, FixSink& sink)
    : anchors_(anchors), pipelines_(std::move(pipelines)), options_(options), sink_(sink) {
  if (pipelines_.empty()) throw std::invalid_argument("live engine: no pipeline configured");
  noticed_ = std::make_unique<std::atomic<bool>[]>(pipelines_.size());
  if (options_.assembler.anchors == 0) options_.assembler.anchors = anchors_.size();
  int n = options_.workers > 0 ? options_.workers : static_cast<int>(std::thread::hardware_concurrency());
  if (n < 1) n = 1;
  for (int i = 0; i < n; ++i) workers_.push_back(std::make_unique<Worker>(*this, options_.queue_capacity));
}

LiveEngine::~LiveEngine() { workers_.clear(); }

bool LiveEngine::submit(const Epoch& part, bool complete, double arrival) {
  const size_t h = std::hash<std::string_view>{}(part.tag);
  return workers_[h % workers_.size()]->submit(part, complete, arrival);
}

void LiveEngine::drain() {
  for (auto& w : workers_) w->drain();
}

LiveCounters LiveEngine::counters() const {
  LiveCounters c;
  for (const auto& w : workers_) w->snapshot(c);
  return c;
}

}  // namespace rtls::engine
