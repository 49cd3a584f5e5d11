// Throughput of the TDOA hot paths of the ranging layer (Google Benchmark):
//   BlinkAssembly/<anchors>   arrivals per second through BlinkAssembler::add (8 tags blinking at
//                             10 Hz, every anchor receiving, delivery order shuffled by ≤ 1 ms)
//   WirelessSyncUpdate        sync packets per second through WirelessSync::on_sync (8 anchors)
//   WirelessSyncCorrect       arrivals per second through WirelessSync::to_reference
//   TdoaPipeline              raw events per second through the whole chain (unwrap, sync, assembly,
//                             differences, gate), 8 anchors, 8 tags at 10 Hz, sync at 10 Hz
//                             (ranging/arrival_sim.hpp)
// Counter allocs_per_item: heap allocations per item, counted (alloc_check.hpp) over one untimed pass
// after a warm-up pass; must be 0.
//
//   build/bin/ranging_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "alloc_check.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/ranging/arrival_sim.hpp"
#include "rtls/ranging/blink_assembly.hpp"
#include "rtls/ranging/dw1000_time.hpp"
#include "rtls/ranging/tdoa_pipeline.hpp"
#include "rtls/ranging/wireless_sync.hpp"

namespace {

using namespace rtls::ranging;

std::vector<Arrival> arrival_stream(int anchors, int tags, int blinks, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  struct D {
    double deliver;
    Arrival a;
  };
  std::vector<D> d;
  for (int k = 0; k < blinks; ++k)
    for (int tag = 0; tag < tags; ++tag) {
      const double t = 0.1 * k + 0.1 * tag / tags;
      for (int i = 0; i < anchors; ++i) {
        const Arrival a{tag, static_cast<uint32_t>(k % 256), i, t + 1e-7 * u(rng)};
        d.push_back({a.t + 1e-3 * u(rng), a});
      }
    }
  std::sort(d.begin(), d.end(), [](const D& a, const D& b) { return a.deliver < b.deliver; });
  std::vector<Arrival> out;
  for (const auto& x : d) out.push_back(x.a);
  return out;
}

void BM_BlinkAssembly(benchmark::State& state) {
  const int anchors = static_cast<int>(state.range(0));
  const auto stream = arrival_stream(anchors, 8, 200, 1);
  BlinkAssemblyOptions o;
  o.hold = 2e-3;
  uint64_t emitted = 0;
  const auto sink = [&](const AssembledBlink& b) { emitted += static_cast<uint64_t>(b.count); };
  // Time is shifted per pass so that the stream never looks old to the assembler.
  double shift = 0.0;
  const auto pass = [&](BlinkAssembler& a) {
    for (Arrival x : stream) {
      x.t += shift;
      a.add(x, sink);
    }
    shift += 100.0;
  };
  BlinkAssembler assembler(o);
  pass(assembler);
  double allocs = 0;
  {
    const rtls::bench::AllocationScope scope;
    pass(assembler);
    allocs = scope.per(static_cast<double>(stream.size()));
  }
  for (auto _ : state) pass(assembler);
  benchmark::DoNotOptimize(emitted);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(stream.size()));
  state.counters["allocs_per_item"] = allocs;
}
BENCHMARK(BM_BlinkAssembly)->Arg(4)->Arg(8)->Arg(16);

struct SyncFixture {
  static constexpr int kAnchors = 8;
  std::vector<double> tof = std::vector<double>(kAnchors, 30e-9);
  std::vector<double> drift;
  SyncFixture() {
    for (int i = 0; i < kAnchors; ++i) drift.push_back(-20e-6 + 5e-6 * i);
  }
  double local(int i, double t) const { return 3.0 * i + (1 + drift[static_cast<size_t>(i)]) * t; }
};

void BM_WirelessSyncUpdate(benchmark::State& state) {
  const SyncFixture f;
  WirelessSync sync(0, f.tof);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0, 100e-12);
  std::vector<double> n(4096);
  for (double& x : n) x = noise(rng);
  int64_t k = 0;
  const auto one = [&] {
    const int i = 1 + static_cast<int>(k % (SyncFixture::kAnchors - 1));
    const double t = 0.1 * static_cast<double>(k / (SyncFixture::kAnchors - 1));
    sync.on_sync(i, f.local(i, t + 30e-9) + n[static_cast<size_t>(k % 4096)], t);
    ++k;
  };
  for (int j = 0; j < 1000; ++j) one();
  double allocs = 0;
  {
    const rtls::bench::AllocationScope scope;
    for (int j = 0; j < 1000; ++j) one();
    allocs = scope.per(1000);
  }
  for (auto _ : state) one();
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
  state.counters["allocs_per_item"] = allocs;
}
BENCHMARK(BM_WirelessSyncUpdate);

void BM_WirelessSyncCorrect(benchmark::State& state) {
  const SyncFixture f;
  WirelessSync sync(0, f.tof);
  for (int k = 0; k < 20; ++k)
    for (int i = 1; i < SyncFixture::kAnchors; ++i) sync.on_sync(i, f.local(i, 0.1 * k + 30e-9), 0.1 * k);
  int64_t k = 0;
  double acc = 0;
  for (auto _ : state) {
    const int i = 1 + static_cast<int>(k % (SyncFixture::kAnchors - 1));
    const auto tau = sync.to_reference(i, f.local(i, 1.9 + 1e-6 * static_cast<double>(k % 1000)));
    acc += tau.value_or(0.0);
    ++k;
  }
  benchmark::DoNotOptimize(acc);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()));
}
BENCHMARK(BM_WirelessSyncCorrect);

void BM_TdoaPipeline(benchmark::State& state) {
  rtls::AnchorSet anchors;
  for (int i = 0; i < 8; ++i)
    anchors.add({std::to_string(i),
                 rtls::Vec3(20.0 * (i % 4 == 1 || i % 4 == 2), 15.0 * (i % 4 >= 2), i < 4 ? 3.0 : 0.3), 0.0});
  std::vector<rtls::Vec3> tags;
  for (int tag = 0; tag < 8; ++tag) tags.emplace_back(2 + 2 * tag, 3 + tag, 1);
  ArrivalSimOptions so;
  so.duration = 20.0;
  so.blink_period = 0.1;
  so.seed = 3;
  const std::vector<RawArrival> events = simulate_arrivals(anchors, random_clocks(8, 20e-6, 3), tags, so);
  uint64_t tdoas = 0;
  const auto sink = [&](const TdoaBlink& b) { tdoas += static_cast<uint64_t>(b.count); };
  const TdoaPipelineOptions o;
  double allocs = 0;
  {
    TdoaPipeline warm(anchors, o);
    for (const auto& e : events) warm.push(e, sink);
    TdoaPipeline p(anchors, o);
    const rtls::bench::AllocationScope scope;
    for (const auto& e : events) p.push(e, sink);
    allocs = scope.per(static_cast<double>(events.size()));
  }
  for (auto _ : state) {
    state.PauseTiming();
    TdoaPipeline p(anchors, o);
    state.ResumeTiming();
    for (const auto& e : events) p.push(e, sink);
    p.finish(sink);
  }
  benchmark::DoNotOptimize(tdoas);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(events.size()));
  state.counters["allocs_per_item"] = allocs;
}
BENCHMARK(BM_TdoaPipeline);

}  // namespace

BENCHMARK_MAIN();
