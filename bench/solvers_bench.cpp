// Fixes per second of every one-shot solver on generated problems (Google Benchmark).
//
// One benchmark per solver × measurement kind × anchor count, named "<method>/<kind>/<anchors>". Each
// benchmark iteration is one complete fix (rtls::solve on one epoch, default SolveOptions, so the
// iterative solvers include their closed-form initial guess and every solver its covariance); the
// problems are generated once, outside the timed loop, by sim::random_problems with a fixed seed and
// used round-robin. Counters:
//   items_per_second  fixes per second
//   allocs_per_fix    heap allocations per fix (alloc_check.hpp), counted over an untimed pass over the
//                     batch after a warm-up pass; must be 0
//   fail_frac         fraction of the batch whose status was not kOk (untimed pre-pass)
//   rmse_m            3D RMS error of the successful fixes against the truth (untimed pre-pass)
//
//   build-bench/bin/solvers_bench --benchmark_min_time=0.2
//   build-bench/bin/solvers_bench --alloc_check     # exit status 1 if any solver allocates per fix
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <utility>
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
    case Kind::kToa:
      return "toa";
    case Kind::kTdoa:
      return "tdoa";
    case Kind::kAoa:
      return "aoa";
    case Kind::kHybrid:
      return "tdoa+aoa";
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
      b.epochs[k].aoas.push_back(
          {i, pred.value(0) + noise(rng), pred.value(1) + noise(rng), defaults.angle_sigma});
    }
  }
}

Problems make_problems(Kind kind, int anchors) {
  Problems p;
  switch (kind) {
    case Kind::kToa:
      p.batch = rtls::sim::random_problems(MeasurementKind::kToa, anchors, kBatch, kSeed);
      break;
    case Kind::kTdoa:
      p.batch = rtls::sim::random_problems(MeasurementKind::kTdoa, anchors, kBatch, kSeed);
      break;
    case Kind::kAoa:
      p.batch = rtls::sim::random_problems(MeasurementKind::kAoa, anchors, kBatch, kSeed);
      break;
    case Kind::kHybrid:
      p.batch = rtls::sim::random_problems(MeasurementKind::kTdoa, anchors, kBatch, kSeed);
      add_angles(p.batch, kSeed);
      break;
  }
  for (const auto& e : p.batch.epochs) p.views.push_back(e.view());
  return p;
}

/// The untimed figures of one benchmark, computed on its first call only (Google Benchmark calls the
/// function several times while it sizes the iteration count).
struct Stats {
  double allocs_per_fix = 0.0;
  double fail_frac = 0.0;
  double rmse_m = -1.0;
};

const Problems& problems_for(Kind kind, int anchors) {
  static std::map<std::pair<Kind, int>, Problems> cache;
  auto it = cache.find({kind, anchors});
  if (it == cache.end()) it = cache.emplace(std::pair{kind, anchors}, make_problems(kind, anchors)).first;
  return it->second;
}

void run_solver(benchmark::State& state, const std::string& name, Method method, Kind kind, int anchors) {
  const Problems& problems = problems_for(kind, anchors);
  const rtls::SolveOptions options;
  const auto& views = problems.views;
  const size_t n = views.size();
  auto one_fix = [&](size_t k) {
    rtls::SolveResult r = rtls::solve(method, problems.batch.anchors, views[k], options);
    benchmark::DoNotOptimize(r);
  };

  static std::map<std::string, Stats> stats_cache;
  auto it = stats_cache.find(name);
  if (it == stats_cache.end()) {
    Stats st;
    int failures = 0;
    double se = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const rtls::SolveResult r = rtls::solve(method, problems.batch.anchors, views[i], options);
      if (r.ok())
        se += (r.p - problems.batch.truth[i]).squaredNorm();
      else
        ++failures;
    }
    st.fail_frac = static_cast<double>(failures) / static_cast<double>(n);
    const int ok = static_cast<int>(n) - failures;
    if (ok > 0) st.rmse_m = std::sqrt(se / ok);
    st.allocs_per_fix = rtls::bench::allocations_per_call(n, one_fix);
    it = stats_cache.emplace(name, st).first;
  }

  size_t i = 0;
  for (auto _ : state) {
    one_fix(i);
    if (++i == n) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["allocs_per_fix"] = it->second.allocs_per_fix;
  state.counters["fail_frac"] = it->second.fail_frac;
  state.counters["rmse_m"] = it->second.rmse_m;
}

struct Family {
  Method method;
  Kind kind;
  std::vector<int> anchors;
};

std::vector<Family> families() {
  const std::vector<int> sizes = {4, 8, 16};
  return {
      {Method::kTrilateration, Kind::kToa, sizes},
      {Method::kLs, Kind::kToa, sizes},
      {Method::kLsCentred, Kind::kToa, sizes},
      {Method::kWls, Kind::kToa, sizes},
      {Method::kGn, Kind::kToa, sizes},
      {Method::kLm, Kind::kToa, sizes},
      {Method::kRobust, Kind::kToa, sizes},
      {Method::kConsensus, Kind::kToa, sizes},
      {Method::kChan, Kind::kTdoa, sizes},
      {Method::kTdoaClosed, Kind::kTdoa, {4}},
      {Method::kGn, Kind::kTdoa, sizes},
      {Method::kLm, Kind::kTdoa, sizes},
      {Method::kRobust, Kind::kTdoa, sizes},
      {Method::kConsensus, Kind::kTdoa, sizes},
      {Method::kAoaMidpoint, Kind::kAoa, {2}},
      {Method::kAoaLs, Kind::kAoa, sizes},
      {Method::kGn, Kind::kAoa, sizes},
      {Method::kLm, Kind::kAoa, sizes},
      {Method::kHybrid, Kind::kHybrid, sizes},
  };
}

std::string benchmark_name(const Family& f, int anchors) {
  std::string name(rtls::method_name(f.method));
  name += '/';
  name += kind_name(f.kind);
  name += '/';
  name += std::to_string(anchors);
  return name;
}

void register_all() {
  for (const auto& f : families()) {
    for (const int a : f.anchors) {
      const std::string name = benchmark_name(f, a);
      benchmark::RegisterBenchmark(
          name.c_str(), [name, f, a](benchmark::State& s) { run_solver(s, name, f.method, f.kind, a); });
    }
  }
}

/// --alloc_check: counts the heap allocations per fix of every benchmark's solver (untimed) and fails
/// if any is non-zero. Exit 0 = allocation-free, 1 = some solver allocates, 77 = counter unavailable.
int alloc_check() {
  if (!rtls::bench::heap_counter_works()) {
    std::printf("alloc_check: heap allocation counter unavailable (sanitizer build?), skipped\n");
    return 77;
  }
  const rtls::SolveOptions options;
  int failing = 0;
  for (const auto& f : families()) {
    for (const int a : f.anchors) {
      const Problems& problems = problems_for(f.kind, a);
      const double per_fix = rtls::bench::allocations_per_call(problems.views.size(), [&](size_t k) {
        rtls::SolveResult r = rtls::solve(f.method, problems.batch.anchors, problems.views[k], options);
        benchmark::DoNotOptimize(r);
      });
      std::printf("%-22s allocs_per_fix=%g\n", benchmark_name(f, a).c_str(), per_fix);
      if (per_fix != 0.0) ++failing;
    }
  }
  std::printf("alloc_check: %s\n",
              failing == 0 ? "every solver is allocation-free" : "SOME SOLVERS ALLOCATE");
  return failing == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string_view(argv[i]) == "--alloc_check") return alloc_check();
  if (!rtls::bench::heap_counter_works()) std::fprintf(stderr, "warning: heap allocation counter inactive\n");
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
