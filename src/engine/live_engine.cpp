#include "rtls/engine/live_engine.hpp"

#include <bit>
#include <chrono>
#include <condition_variable>
#include <functional>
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
  uint64_t get() const { return v.load(std::memory_order_relaxed); }
};
}  // namespace

// One worker: a ring of reusable slots (their Epoch vectors keep their capacity, so a steady stream
// does not allocate), the assembler and the pipelines of its tags.
class LiveEngine::Worker final : public EpochSink {
 public:
  Worker(LiveEngine& engine, size_t capacity)
      : engine_(engine), assembler_(engine.options_.assembler), slots_(std::bit_ceil(capacity)),
        mask_(slots_.size() - 1), thread_([this] { run(); }) {}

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
    Slot& s = slots_[tail_ & mask_];
    s.epoch.t = part.t;
    s.epoch.tag = part.tag;
    s.epoch.ranges.assign(part.ranges.begin(), part.ranges.end());
    s.epoch.tdoas.assign(part.tdoas.begin(), part.tdoas.end());
    s.epoch.aoas.assign(part.aoas.begin(), part.aoas.end());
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
    c.skipped += skipped_.get();
    c.unmatched += unmatched_.get();
    std::lock_guard lock(stats_mutex_);
    c.assembler.add(assembler_stats_);
    c.tags += tags_;
  }

  void on_epoch(const Epoch& epoch, double arrival) override {
    epochs_.inc();
    TagPipeline* p = pipeline_of(epoch.tag);
    if (p == nullptr) {
      unmatched_.inc();
      return;
    }
    const char* why = "";
    switch (p->process(epoch, fix_, why)) {
      case PipelineEvent::kFix:
        fixes_.inc();
        engine_.sink_.on_fix(fix_, arrival);
        break;
      case PipelineEvent::kSolveFailed: solve_failed_.inc(); break;
      case PipelineEvent::kRejected: rejected_.inc(); break;
      case PipelineEvent::kWaiting: waiting_.inc(); break;
      case PipelineEvent::kSkipped: skipped_.inc(); break;
    }
  }

 private:
  struct Slot {
    Epoch epoch;
    bool complete = false;
    double arrival = 0.0;
  };

  TagPipeline* pipeline_of(const std::string& tag) {
    auto it = pipelines_.find(tag);
    if (it != pipelines_.end()) return it->second.get();
    const int k = match_pipeline(engine_.pipelines_, tag);
    std::unique_ptr<TagPipeline> p;
    if (k >= 0) p = std::make_unique<TagPipeline>(engine_.pipelines_[static_cast<size_t>(k)], engine_.anchors_);
    TagPipeline* raw = p.get();
    pipelines_.emplace(tag, std::move(p));  // unmatched tags are remembered as nullptr
    return raw;
  }

  void process(Slot& s) {
    if (s.complete) {
      assembler_.note_complete(s.epoch.tag, s.epoch.t);
      on_epoch(s.epoch, s.arrival);
    } else {
      assembler_.add(s.epoch, s.arrival, *this);
    }
  }

  void publish_stats() {
    std::lock_guard lock(stats_mutex_);
    assembler_stats_ = assembler_.counters();
    tags_ = static_cast<int>(pipelines_.size());
  }

  void run() {
    const double interval = engine_.options_.expire_interval;
    double last_expire = monotonic_now();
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
      for (uint64_t i = 0; i < n; ++i) process(slots_[(head + i) & mask_]);
      const double now = monotonic_now();
      if (now - last_expire >= interval) {
        assembler_.expire(now, *this);
        last_expire = now;
      }
      bool drained_now = false;
      {
        std::lock_guard lock(mutex_);
        head_ += n;
        if (drain_target > drained_) drained_now = true;  // all that preceded the request is done
      }
      if (drained_now) {
        assembler_.flush(*this);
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
        publish_stats();
        return;
      }
    }
  }

  LiveEngine& engine_;
  LiveAssembler assembler_;
  std::unordered_map<std::string, std::unique_ptr<TagPipeline>> pipelines_;
  Fix fix_;

  mutable std::mutex mutex_;
  std::condition_variable cv_, done_cv_;
  std::vector<Slot> slots_;
  size_t mask_;
  uint64_t head_ = 0, tail_ = 0;
  uint64_t drain_requested_ = 0, drained_ = 0;
  bool stop_ = false, sleeping_ = false;

  Counter submitted_, shed_, epochs_, fixes_, solve_failed_, rejected_, waiting_, skipped_, unmatched_;
  mutable std::mutex stats_mutex_;
  AssemblerCounters assembler_stats_;
  int tags_ = 0;

  std::thread thread_;  // last: starts after every other member is constructed
};

LiveEngine::LiveEngine(const AnchorSet& anchors, std::vector<PipelineSpec> pipelines, const LiveOptions& options,
                       FixSink& sink)
    : anchors_(anchors), pipelines_(std::move(pipelines)), options_(options), sink_(sink) {
  if (pipelines_.empty()) throw std::invalid_argument("live engine: no pipeline configured");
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
