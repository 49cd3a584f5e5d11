// History write throughput: rows/s pushed and committed to SQLite (WAL, synchronous=NORMAL) for
// transactions of at most 256 and 4096 rows. One iteration pushes 20,000 fixes from one thread and
// waits for flush(); rows_per_s counts committed rows. The database lives in $TMPDIR (default /tmp).
//   build/bin/serve_history_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "rtls/serve/history.hpp"

namespace {

using namespace rtls;
using namespace rtls::serve;

Fix bench_fix(int i) {
  Fix f;
  f.tag = "FF" + std::to_string(i % 64);
  f.t = 1765670400.0 + 0.01 * i;
  f.p = Vec3(0.01 * i, 5.0, 1.5);
  f.cov << 0.002, 0.0001, 0.0, 0.0001, 0.0019, 0.0, 0.0, 0.0, 0.004;
  f.method = Method::kEkf;
  f.n_meas = 6;
  f.residual = 0.012;
  f.iterations = 1;
  f.anchors = {"A1", "A2", "A3", "A4", "A5", "A6"};
  return f;
}

void BM_HistoryCommit(benchmark::State& st) {
  const char* tmp = std::getenv("TMPDIR");
  const auto dir =
      std::filesystem::path(tmp ? tmp : "/tmp") / ("rtls-history-bench-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  constexpr int kRows = 20000;
  std::vector<Fix> fixes;
  for (int i = 0; i < kRows; ++i) fixes.push_back(bench_fix(i));
  uint64_t committed = 0, batches = 0;
  {
    HistoryOptions o;
    o.path = dir / "history.db";
    o.batch_rows = static_cast<int>(st.range(0));
    o.retention = 0.0;
    History h(o);
    for (auto _ : st) {
      for (const Fix& f : fixes) h.push(f, 2);
      h.flush();
    }
    committed = h.counters().committed;
    batches = h.counters().batches;
    if (h.counters().shed + h.counters().failed > 0) st.SkipWithError("rows were shed or failed");
  }
  st.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(committed), benchmark::Counter::kIsRate);
  st.counters["rows_per_batch"] =
      batches ? static_cast<double>(committed) / static_cast<double>(batches) : 0.0;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_HistoryCommit)->Arg(256)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
