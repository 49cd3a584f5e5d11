// Channel classification cost (rtls::nlos): features of one reading, the threshold rule and the
// boosted trees per measurement and per batch, and training time on the public Bielefeld table
// (skipped if ../shared/data is absent). docs/performance.md "NLOS identification" quotes it:
//   build/bin/nlos_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

#include "alloc_check.hpp"
#include "rtls/io/channel_table_io.hpp"
#include "rtls/nlos/classifier.hpp"
#include "rtls/nlos/cross_validation.hpp"
#include "rtls/nlos/mitigation.hpp"

namespace {

using namespace rtls;
using namespace rtls::nlos;

const std::vector<io::ChannelRow>& table() {
  static const std::vector<io::ChannelRow> rows = [] {
    const std::filesystem::path p = std::filesystem::path(RTLS_SOURCE_DIR) / ".." / "shared" / "data" /
                                    "bielefeld-nlos" / "uwbTestDataSetDiffScenarios_balanced.csv";
    if (!std::filesystem::exists(p)) return std::vector<io::ChannelRow>{};
    io::Diagnostics diag;
    return io::read_channel_table(p, diag);
  }();
  return rows;
}

LabelledSet the_set(int rows) {
  std::vector<ChannelReading> r;
  std::vector<ChannelClass> y;
  const size_t stride = std::max<size_t>(1, table().size() / static_cast<size_t>(rows));  // every class
  for (size_t i = 0; i < table().size() && static_cast<int>(r.size()) < rows; i += stride) {
    r.push_back(table()[i].reading);
    y.push_back(*table()[i].label);
  }
  return make_set(r, y, all_features(), 3);
}

void BM_Features(benchmark::State& st) {
  if (table().empty()) return st.SkipWithError("shared data not found");
  const FeatureList all = all_features();
  std::array<double, kFeatureCount> f{};
  size_t i = 0;
  rtls::bench::AllocationScope scope;
  for (auto _ : st) {
    benchmark::DoNotOptimize(extract_features(table()[i].reading, all, f));
    i = (i + 1) % table().size();
  }
  st.counters["allocs_per_reading"] = scope.per(static_cast<double>(st.iterations()));
}
BENCHMARK(BM_Features);

// The SVM's cost grows with its support vectors, so with the rows it was trained on (6 000 here, a
// fifth of a fold, to keep the set-up short); the MLP's does not depend on its training, which is
// cut to 20 iterations for the same reason.
void BM_Classify(benchmark::State& st, ModelKind kind, int train_rows) {
  if (table().empty()) return st.SkipWithError("shared data not found");
  const LabelledSet set = the_set(36015);
  TrainOptions o;
  o.mlp_epochs = 20;
  const auto model = train(kind, the_set(train_rows), o);
  size_t i = 0;
  rtls::bench::AllocationScope scope;
  for (auto _ : st) {
    ClassProbabilities p;
    benchmark::DoNotOptimize(model->classify(set.row(i), &p));
    i = (i + 1) % set.rows();
  }
  st.counters["allocs_per_reading"] = scope.per(static_cast<double>(st.iterations()));
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK_CAPTURE(BM_Classify, threshold, ModelKind::kThreshold, 36015);
BENCHMARK_CAPTURE(BM_Classify, xgb, ModelKind::kXgboost, 36015);
BENCHMARK_CAPTURE(BM_Classify, rf, ModelKind::kForest, 36015);
BENCHMARK_CAPTURE(BM_Classify, nb, ModelKind::kBayes, 36015);
BENCHMARK_CAPTURE(BM_Classify, svm_6k, ModelKind::kSvm, 6000);
BENCHMARK_CAPTURE(BM_Classify, mlp, ModelKind::kMlp, 6000);

// One epoch of eight ranges, three judged NLOS, through each mitigation: the per-epoch cost
// (including the copy of the eight records that exclude needs back) and that it allocates nothing.
void BM_Mitigate(benchmark::State& st, Mitigation mode) {
  std::vector<RangeMeas> ranges(8), list;
  list.reserve(8);
  std::vector<Judgement> j(8);
  for (size_t i = 0; i < 8; ++i) {
    ranges[i].anchor = static_cast<int>(i);
    ranges[i].range = 3.0 + static_cast<double>(i);
    j[i].known = true;
    j[i].cls = i % 3 == 1 ? ChannelClass::kNlos : ChannelClass::kLos;
    j[i].p = {i % 3 == 1 ? 0.1 : 0.95, i % 3 == 1 ? 0.9 : 0.05, 0.0};
    j[i].bias = i % 3 == 1 ? 0.4 : kNaN;
  }
  MitigationOptions o;
  o.mode = mode;
  rtls::bench::AllocationScope scope;
  for (auto _ : st) {
    list.assign(ranges.begin(), ranges.end());  // into the reserved capacity: no allocation
    benchmark::DoNotOptimize(mitigate(list, j, o));
  }
  st.counters["allocs_per_epoch"] = scope.per(static_cast<double>(st.iterations()));
}
BENCHMARK_CAPTURE(BM_Mitigate, weight, Mitigation::kWeight);
BENCHMARK_CAPTURE(BM_Mitigate, scale, Mitigation::kScale);
BENCHMARK_CAPTURE(BM_Mitigate, exclude, Mitigation::kExclude);
BENCHMARK_CAPTURE(BM_Mitigate, correct, Mitigation::kCorrect);

void BM_ClassifyBatch(benchmark::State& st) {
  if (table().empty()) return st.SkipWithError("shared data not found");
  const LabelledSet set = the_set(36015);
  const auto model = train(ModelKind::kXgboost, set);
  std::vector<ClassProbabilities> p;
  for (auto _ : st) {
    model->probabilities_batch(set, p);
    benchmark::DoNotOptimize(p.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(set.rows()));
}
BENCHMARK(BM_ClassifyBatch)->Unit(benchmark::kMillisecond);

void BM_TrainXgb(benchmark::State& st) {
  if (table().empty()) return st.SkipWithError("shared data not found");
  const LabelledSet set = the_set(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(train(ModelKind::kXgboost, set));
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(set.rows()));
}
BENCHMARK(BM_TrainXgb)->Arg(28812)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
