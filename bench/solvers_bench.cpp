// Fixes per second of every one-shot solver on generated problems (Google Benchmark).
//
// One benchmark per solver × measurement kind × anchor count, named "<method>/<kind>/<anchors>". Each
// benchmark iteration is one complete fix (rtls::solve on one epoch, default SolveOptions, so the
// iterative solvers include their closed-form initial guess and every solver its covariance); the
// problems are generated once, outside the timed loop, by sim::random_problems with a fixed seed and
// used round-robin. Counters:
//   items_per_second  fixes per second
//   allocs_per_fix    heap allocations per fix inside the timed loop (alloc_check.hpp; must be 0)
//   fail_frac         fraction of the batch whose status was not kOk (untimed pre-pass)
//   rmse_m            3D RMS error of the successful fixes against the truth (untimed pre-pass)
//
//   build-bench/bench/solvers_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "alloc_check.hpp"
#include "rtls/models/aoa_model.hpp"
#include "rtls/sim/random_problems.hpp"
#include "rtls/solve/solvers.hpp"

namespace {

using rtls::Method;
using rtls::sim::MeasurementKind;

constexpr int kBatch = 1024;
constexpr uint64_t kSeed = 20240611;

enum class Kind { kToa, kTdoa, kAoa, kHybrid };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::kToa: return "toa";
    case Kind::kTdoa: return "tdoa";
    case Kind::kAoa: return "aoa";
    case Kind::kHybrid: return "tdoa+aoa";
  }
  return "?";
}

struct Problems {
  rtls::sim::ProblemBatch batch;
  std::vector<rtls::MeasurementView> views;
};

// TDOAs of every anchor against anchor 0 plus an AoA (azimuth, elevation) at every anchor, all of one tag
// position: the TDOA batch of random_problems with angles added from an independent, seeded stream.
void add_angles(rtls::sim::ProblemBatch& b, uint64_t seed) {
  const rtls::sim::ProblemOptions defaults;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> noise(0.0, defaults.angle_sigma);
  for (size_t k = 0; k < b.epochs.size(); ++k) {
    for (int i = 0; i < b.anchors.size(); ++i) {
      const auto pred = rtls::models::predict_aoa(b.truth[k], b.anchors.position(i));
      b.epochs[k].aoas.push_back({i, pred.value(0) + noise(rng), pred.value(1) + noise(rng), defaults.angle_sigma});
    }
  }
}

Problems make_problems(Kind kind, int anchors) {
  Problems p;
  switch (kind) {
    case Kind::kToa: p.batch = rtls::sim::random_problems(MeasurementKind::kToa, anchors, kBatch, kSeed); break;
    case Kind::kTdoa: p.batch = rtls::sim::random_problems(MeasurementKind::kTdoa, anchors, kBatch, kSeed); break;
    case Kind::kAoa: p.batch = rtls::sim::random_problems(MeasurementKind::kAoa, anchors, kBatch, kSeed); break;
    case Kind::kHybrid:
      p.batch = rtls::sim::random_problems(MeasurementKind::kTdoa, anchors, kBatch, kSeed);
      add_angles(p.batch, kSeed);
      break;
  }
  for (const auto& e : p.batch.epochs) p.views.push_back(e.view());
  return p;
}

void run_solver(benchmark::State& state, Method method, Kind kind, int anchors) {
  const Problems problems = make_problems(kind, anchors);
  const rtls::SolveOptions options;
  const auto& views = problems.views;
  const size_t n = views.size();

  int failures = 0;
  double se = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const rtls::SolveResult r = rtls::solve(method, problems.batch.anchors, views[i], options);
    if (r.ok())
      se += (r.p - problems.batch.truth[i]).squaredNorm();
    else
      ++failures;
  }

  size_t i = 0;
  const rtls::bench::AllocationScope allocations;
  for (auto _ : state) {
    rtls::SolveResult r = rtls::solve(method, problems.batch.anchors, views[i], options);
    benchmark::DoNotOptimize(r);
    if (++i == n) i = 0;
  }
  const double allocs_per_fix = allocations.per(static_cast<double>(state.iterations()));

  state.SetItemsProcessed(state.iterations());
  state.counters["allocs_per_fix"] = allocs_per_fix;
  state.counters["fail_frac"] = static_cast<double>(failures) / static_cast<double>(n);
  state.counters["rmse_m"] = failures < static_cast<int>(n) ? std::sqrt(se / static_cast<double>(static_cast<int>(n) - failures)) : -1.0;
}

struct Family {
  Method method;
  Kind kind;
  std::vector<int> anchors;
};

void register_all() {
  const std::vector<int> sizes = {4, 8, 16};
  const std::vector<Family> families = {
      {Method::kTrilateration, Kind::kToa, sizes},
      {Method::kLs, Kind::kToa, sizes},
      {Method::kLsCentred, Kind::kToa, sizes},
      {Method::kWls, Kind::kToa, sizes},
      {Method::kGn, Kind::kToa, sizes},
      {Method::kLm, Kind::kToa, sizes},
      {Method::kRobust, Kind::kToa, sizes},
      {Method::kChan, Kind::kTdoa, sizes},
      {Method::kTdoaClosed, Kind::kTdoa, {4}},
      {Method::kGn, Kind::kTdoa, sizes},
      {Method::kLm, Kind::kTdoa, sizes},
      {Method::kRobust, Kind::kTdoa, sizes},
      {Method::kAoaMidpoint, Kind::kAoa, {2}},
      {Method::kAoaLs, Kind::kAoa, sizes},
      {Method::kGn, Kind::kAoa, sizes},
      {Method::kLm, Kind::kAoa, sizes},
      {Method::kHybrid, Kind::kHybrid, sizes},
  };
  for (const auto& f : families) {
    for (const int a : f.anchors) {
      const std::string name =
          std::string(rtls::method_name(f.method)) + "/" + kind_name(f.kind) + "/" + std::to_string(a);
      benchmark::RegisterBenchmark(name.c_str(), [f, a](benchmark::State& s) { run_solver(s, f.method, f.kind, a); });
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
