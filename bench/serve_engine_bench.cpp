// Throughput of the live engine (engine/live_engine.hpp): complete TWR epochs of 256 tags submitted
// from one thread as fast as the workers take them (a full queue blocks the producer), solved by the
// worker pool, counted by a sink. Reported: the sustained fixes/s and the latency from submission to
// the sink at saturation (bounded by the queue depth, so it says little; latency at a given load is
// what `rtls loadgen` measures). The end-to-end figure over UDP with every output is
// `rtls loadgen` against `rtls serve` (docs/performance.md §Server).
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "rtls/engine/live_engine.hpp"
#include "rtls/serve/latency.hpp"

namespace {

using namespace rtls;

struct CountingSink : engine::FixSink {
  std::atomic<uint64_t> fixes{0};
  serve::LatencyHistogram latency;
  void on_fix(const Fix&, double arrival) override {
    latency.record(engine::monotonic_now() - arrival);
    fixes.fetch_add(1, std::memory_order_relaxed);
  }
};

AnchorSet anchors_of(int n) {
  std::vector<Anchor> a;
  for (int i = 0; i < n; ++i) {
    const double phi = 2.0 * 3.141592653589793 * i / n;
    a.push_back(
        {fmt::format("A{}", i), {10 + 10 * std::cos(phi), 10 + 10 * std::sin(phi), i % 2 ? 3.0 : 0.5}});
  }
  return AnchorSet(std::move(a));
}

std::vector<Epoch> epochs_of(const AnchorSet& anchors, int count, int tags) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 0.05);
  std::vector<Epoch> out(static_cast<size_t>(count));
  for (int k = 0; k < count; ++k) {  // every tag walks a circle of its own at 1 m/s, 10 Hz
    Epoch& e = out[static_cast<size_t>(k)];
    const int tag = k % tags, round = k / tags;
    e.tag = fmt::format("T{}", tag);  // not "T" + to_string: GCC 12 -O3 -Wrestrict false positive
    e.t = 0.1 * round;
    const double phase = 0.2 * tag + 0.025 * round;
    const Vec3 p(10 + 4 * std::cos(phase), 10 + 4 * std::sin(phase), 1.2);
    for (int i = 0; i < anchors.size(); ++i)
      e.ranges.push_back({i, (p - anchors.position(i)).norm() + n(rng), 0.05});
  }
  return out;
}

void BM_LiveEngine(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  const AnchorSet anchors = anchors_of(static_cast<int>(state.range(1)));
  auto epochs = epochs_of(anchors, 8192, 256);
  const bool tracking = state.range(2) != 0;
  engine::PipelineSpec p;
  p.solver = Method::kGn;
  if (tracking) {
    p.filter = track::FilterKind::kEkf;
  } else {
    p.filter.reset();
  }
  CountingSink sink;
  engine::LiveOptions o;
  o.workers = workers;
  o.queue_capacity = 4096;
  engine::LiveEngine engine(anchors, {p}, o, sink);
  size_t i = 0;
  uint64_t blocked = 0;
  for (auto _ : state) {  // a full queue blocks the producer here: the rate measured is sustainable
    while (!engine.submit(epochs[i], true, engine::monotonic_now())) {
      ++blocked;
      std::this_thread::yield();
    }
    if (++i == epochs.size()) {  // the next lap of the same paths, later in time
      i = 0;
      for (auto& e : epochs) e.t += 3.2;
    }
  }
  engine.drain();
  const auto c = engine.counters();
  state.counters["fixes/s"] =
      benchmark::Counter(static_cast<double>(sink.fixes.load()), benchmark::Counter::kIsRate);
  state.counters["shed"] = static_cast<double>(c.shed - blocked);  // 0: every refusal was retried
  state.counters["p50_us"] = sink.latency.quantile(0.5) * 1e6;
  state.counters["p99_us"] = sink.latency.quantile(0.99) * 1e6;
  state.SetLabel(tracking ? "ekf" : "gn");
}

}  // namespace

// args: workers, anchors, tracking (0 = one-shot GN, 1 = EKF)
BENCHMARK(BM_LiveEngine)->Args({1, 4, 0})->Args({2, 4, 0})->Args({2, 8, 0})->Args({2, 4, 1})->UseRealTime();

BENCHMARK_MAIN();
