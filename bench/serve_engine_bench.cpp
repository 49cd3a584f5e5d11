// Throughput of the live engine (engine/live_engine.hpp): complete TWR epochs of 256 tags submitted
// from one thread as fast as the workers take them (a full queue blocks the producer), solved by the
// worker pool, counted by a sink. Reported: the sustained fixes/s and the latency from submission to
// the sink at saturation (bounded by the queue depth, so it says little; latency at a given load is
// what `rtls loadgen` measures). The end-to-end figure over UDP with every output is
// `rtls loadgen` against `rtls serve` (docs/performance.md §Server). The nlos variants send receive
// diagnostics with every range and run an XGBoost channel model with weighting in the pipeline.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include "rtls/engine/live_engine.hpp"
#include "rtls/nlos/classifier.hpp"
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

// DW1000-like registers: strong first paths for LOS, weak ones (RX − FP ≈ 13 dB) behind an obstacle.
LinkDiagnostics registers(int anchor, bool los, std::mt19937_64& rng) {
  std::normal_distribution<double> n(1.0, 0.1);
  LinkDiagnostics d;
  d.anchor = anchor;
  d.fp_ampl1 = (los ? 20000.0 : 7000.0) * n(rng);
  d.fp_ampl2 = (los ? 20000.0 : 7000.0) * n(rng);
  d.fp_ampl3 = (los ? 20000.0 : 7000.0) * n(rng);
  d.cir_power = 21188.0 * n(rng);
  d.rxpacc = 981.0;
  d.std_noise = 8.0 * n(rng);
  return d;
}

// A two-class model of the nine radio features, trained on registers drawn as above.
std::shared_ptr<const nlos::Classifier> channel_model() {
  using nlos::Feature;
  nlos::LabelledSet s;
  s.features = {Feature::kFpAmpl1,  Feature::kFpAmpl2,  Feature::kFpAmpl3,
                Feature::kCirPower, Feature::kStdNoise, Feature::kRxpacc,
                Feature::kFpLevel,  Feature::kRxLevel,  Feature::kPowerDiff};
  s.classes = 2;
  std::mt19937_64 rng(5);
  std::array<double, nlos::kFeatureCount> f{};
  for (int i = 0; i < 2000; ++i) {
    const bool los = i % 2 == 0;
    if (nlos::extract_features(nlos::reading_of(registers(0, los, rng)), s.features, f)) continue;
    s.x.insert(s.x.end(), f.begin(), f.begin() + static_cast<std::ptrdiff_t>(s.features.size()));
    s.y.push_back(los ? nlos::ChannelClass::kLos : nlos::ChannelClass::kNlos);
  }
  return nlos::train(nlos::ModelKind::kXgboost, s);
}

std::vector<Epoch> epochs_of(const AnchorSet& anchors, int count, int tags, bool diagnostics = false) {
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
    for (int i = 0; i < anchors.size(); ++i) {
      const bool blocked = (i + k) % 5 == 0;  // one link in five behind an obstacle, 0.8 m long
      e.ranges.push_back({i, (p - anchors.position(i)).norm() + n(rng) + (blocked ? 0.8 : 0.0), 0.05});
      if (diagnostics) e.diagnostics.push_back(registers(i, !blocked, rng));
    }
  }
  return out;
}

void BM_LiveEngine(benchmark::State& state) {
  const int workers = static_cast<int>(state.range(0));
  const AnchorSet anchors = anchors_of(static_cast<int>(state.range(1)));
  const bool nlos = state.range(3) != 0;
  auto epochs = epochs_of(anchors, 8192, 256, nlos);
  const bool tracking = state.range(2) != 0;
  engine::PipelineSpec p;
  p.solver = Method::kGn;
  if (tracking) {
    p.filter = track::FilterKind::kEkf;
  } else {
    p.filter.reset();
  }
  if (nlos) p.nlos.model = channel_model();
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
  if (nlos)
    state.counters["judged/s"] =
        benchmark::Counter(static_cast<double>(c.nlos.judged), benchmark::Counter::kIsRate);
  state.SetLabel(std::string(tracking ? "ekf" : "gn") + (nlos ? "+nlos" : ""));
}

}  // namespace

// args: workers, anchors, tracking (0 = one-shot GN, 1 = EKF), nlos (1 = diagnostics + xgb + weight)
BENCHMARK(BM_LiveEngine)
    ->Args({1, 4, 0, 0})
    ->Args({2, 4, 0, 0})
    ->Args({2, 8, 0, 0})
    ->Args({2, 4, 1, 0})
    ->Args({1, 8, 0, 0})
    ->Args({1, 8, 0, 1})
    ->Args({2, 8, 1, 1})
    ->UseRealTime();

BENCHMARK_MAIN();
