// Cost per fix of the zone machine (ZoneTracker::on_fix, what Server::on_fix adds for zones), with
// <zones> zones of 8 vertices laid out on a grid and 64 tags walking across them:
//   ZoneTrackerOnFix/<zones>
// items/s = fixes/s; allocs_per_fix = heap allocations per fix over one untimed pass after a
// warm-up (alloc_check.hpp): 0 but for the rare fixes that enter or leave a zone.
//
//   build/bin/serve_zones_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "alloc_check.hpp"
#include "rtls/serve/zone_events.hpp"

namespace {

using namespace rtls;

std::vector<serve::Zone> grid_of_zones(int n) {
  std::vector<serve::Zone> zones;
  for (int k = 0; k < n; ++k) {
    serve::Zone z;
    z.name = "zone" + std::to_string(k);
    const double cx = 5.0 + 10.0 * (k % 16), cy = 5.0 + 10.0 * (k / 16);
    for (int v = 0; v < 8; ++v)  // an octagon of radius 4 m
      z.polygon.push_back(
          {cx + 4 * std::cos(v * std::numbers::pi / 4), cy + 4 * std::sin(v * std::numbers::pi / 4)});
    z.z_min = 0;
    z.z_max = 3;
    zones.push_back(std::move(z));
  }
  return zones;
}

void BM_ZoneTrackerOnFix(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  serve::ZoneTracker tracker(grid_of_zones(n), {});
  std::vector<Fix> fixes(64);
  for (size_t i = 0; i < fixes.size(); ++i) fixes[i].tag = "T" + std::to_string(i);
  serve::ZoneTracker::Update u;
  double t = 0;
  // Tag i walks along row i % 16 at 1 m/s, 10 fixes per second.
  auto step = [&](Fix& f, size_t i) {
    f.t = t;
    f.p = Vec3(std::fmod(0.1 * t, 160.0), 5.0 + 10.0 * static_cast<double>(i % 16), 1.0);
    tracker.on_fix(f, 0, u);
  };
  for (int w = 0; w < 100; ++w, t += 0.1)
    for (size_t i = 0; i < fixes.size(); ++i) step(fixes[i], i);
  size_t events = 0;
  for (auto _ : state) {
    for (size_t i = 0; i < fixes.size(); ++i) {
      step(fixes[i], i);
      events += u.events.size();
    }
    t += 0.1;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(fixes.size()));
  state.counters["events_per_fix"] =
      static_cast<double>(events) /
      static_cast<double>(state.iterations() * static_cast<int64_t>(fixes.size()));
  {
    bench::AllocationScope scope;
    for (int w = 0; w < 10; ++w, t += 0.1)
      for (size_t i = 0; i < fixes.size(); ++i) step(fixes[i], i);
    state.counters["allocs_per_fix"] = scope.per(10.0 * static_cast<double>(fixes.size()));
  }
}

BENCHMARK(BM_ZoneTrackerOnFix)->Arg(0)->Arg(8)->Arg(64)->Arg(256)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
