// Anchor calibration cost: N-anchor self-calibration from inter-anchor ranges (8 anchors, every pair
// measured 5 times, σ = 2 cm: MDS start, robust Ceres fit, data snooping, covariance) and tag-assisted
// refinement (8 anchors, a helix of E epochs × 7 TDOAs against anchor 0 from sim::tdoa_blink; bundle
// adjustment on Ceres, anchor-block covariance, and — second argument, β in mm — the mode-limited move).
//   build/bin/calib_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "rtls/calib/anchor_calibration.hpp"
#include "rtls/calib/tag_assisted.hpp"
#include "rtls/sim/tdoa_blinks.hpp"

namespace {

using namespace rtls;

AnchorSet site() {  // UTIL-like: four low, four high on a 7 × 8 m footprint
  return AnchorSet({{"0", {-3.1, -4.0, 0.18}, 0},
                    {"1", {-3.2, 3.8, 2.95}, 0},
                    {"2", {3.7, 3.6, 0.19}, 0},
                    {"3", {4.0, -4.4, 3.18}, 0},
                    {"4", {-3.1, -4.4, 3.02}, 0},
                    {"5", {3.9, -3.9, 0.18}, 0},
                    {"6", {4.1, 3.8, 3.15}, 0},
                    {"7", {-3.1, 3.4, 0.18}, 0}});
}

void BM_CalibrateInterAnchor8(benchmark::State& state) {
  const AnchorSet a = site();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, 0.02);
  std::vector<InterAnchorRange> ranges;
  for (int i = 0; i < a.size(); ++i)
    for (int j = i + 1; j < a.size(); ++j)
      for (int k = 0; k < 5; ++k)
        ranges.push_back({a[i].id, a[j].id, (a.position(i) - a.position(j)).norm() + n(rng), 0.02, 0.0});
  calib::CalibrationOptions o;
  o.origin = std::string(1, '0');  // not a literal: GCC 12 -O3 -Wrestrict false positive
  o.x_axis = std::string(1, '5');
  o.plane = std::string(1, '2');
  o.search = state.range(0) != 0;  // 0: the single fit (--no-search), 1: the consensus search (default)
  for (auto _ : state) {
    const calib::CalibrationResult r = calib::calibrate_anchors(ranges, o);
    if (!r.ok) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.rms_residual);
  }
  state.counters["ranges"] = static_cast<double>(ranges.size());
}
BENCHMARK(BM_CalibrateInterAnchor8)->ArgName("search")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_TagAssisted(benchmark::State& state) {
  const AnchorSet truth = site();
  std::mt19937_64 rng(11);
  sim::TdoaBlinkOptions bo;
  bo.arrival_jitter = 0.1 / 299'792'458.0;  // ≈ 0.14 m per difference
  std::vector<Epoch> epochs;
  for (int k = 0; k < state.range(0); ++k) {
    const double t = 0.1 * k;
    const Vec3 p(1.5 * std::cos(0.4 * t), 1.5 * std::sin(0.4 * t), 1.5 + 0.5 * std::sin(0.2 * t));
    epochs.push_back(sim::tdoa_blink(truth, p, t, bo, rng));
  }
  std::normal_distribution<double> g(0.0, 0.3 / std::sqrt(3.0));
  std::vector<Anchor> moved;
  for (const Anchor& a : truth.all()) moved.push_back({a.id, a.position + Vec3(g(rng), g(rng), g(rng)), 0});
  const AnchorSet start(std::move(moved));
  calib::TagAssistedOptions o;
  o.systematic_error = 0.001 * static_cast<double>(state.range(1));  // mm in the benchmark's name
  for (auto _ : state) {
    const calib::TagAssistedResult r = calib::refine_with_tag(start, epochs, o);
    if (!r.ok) state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.rms_after);
  }
  state.counters["epochs"] = static_cast<double>(epochs.size());
}
BENCHMARK(BM_TagAssisted)->Args({200, 0})->Args({200, 50})->Args({800, 50})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
