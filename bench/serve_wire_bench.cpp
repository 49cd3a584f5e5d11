// Decode throughput of the ingest wire formats (Google Benchmark), datagrams of 16 complete epochs of
// one kind (ranges to every anchor, from sim::random_problems) against an anchor set of 4 or 8:
//   WireJsonDecode/<anchors>    JSON lines (decode_json_lines), one epoch per line
//   WireBinaryDecode/<anchors>  binary (decode_binary)
//   WireJsonEncode/<anchors>, WireBinaryEncode/<anchors>   the encoders (rtls loadgen's side)
// items/s = epochs/s; counter meas_per_s = measurements/s; allocs_per_item = heap allocations per
// epoch over one untimed pass after a warm-up (alloc_check.hpp): 0 for binary.
//
//   build/bin/serve_wire_bench --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "alloc_check.hpp"
#include "rtls/serve/wire.hpp"
#include "rtls/sim/random_problems.hpp"

namespace {

using namespace rtls;

constexpr int kEpochsPerDatagram = 16;
constexpr int kDatagrams = 64;

struct Data {
  sim::ProblemBatch batch;
  std::vector<std::string> json;             // one datagram of lines each
  std::vector<std::vector<uint8_t>> binary;  // one datagram each
};

Data make_data(int anchors) {
  Data d;
  d.batch = sim::random_problems(sim::MeasurementKind::kToa, anchors, kEpochsPerDatagram * kDatagrams, 7);
  for (auto& e : d.batch.epochs) e.tag = "FF" + std::to_string(&e - d.batch.epochs.data());
  for (int g = 0; g < kDatagrams; ++g) {
    std::string text;
    std::vector<uint8_t> bin;
    serve::begin_binary(bin);
    for (int k = 0; k < kEpochsPerDatagram; ++k) {
      const Epoch& e = d.batch.epochs[static_cast<size_t>(g * kEpochsPerDatagram + k)];
      text += serve::encode_json(e, true, d.batch.anchors) + "\n";
      serve::append_binary(bin, e, true);
    }
    serve::end_binary(bin);
    d.json.push_back(std::move(text));
    d.binary.push_back(std::move(bin));
  }
  return d;
}

struct Tally {
  int64_t measurements = 0;
  static void sink(void* c, serve::WireMessage& m) {
    static_cast<Tally*>(c)->measurements += m.epoch.count();
  }
};

template <class Decode>
void run_decode(benchmark::State& state, Decode decode) {
  Tally tally;
  serve::DecodeCounts counts;
  const double allocs = bench::allocations_per_call(static_cast<size_t>(kDatagrams),
                                                    [&](size_t g) { decode(g, tally, counts); }) /
                        kEpochsPerDatagram;
  const int64_t per_pass = tally.measurements / 2;  // the two untimed passes
  for (auto _ : state)
    for (size_t g = 0; g < static_cast<size_t>(kDatagrams); ++g) decode(g, tally, counts);
  if (counts.rejected() != 0) state.SkipWithError(counts.first_error.c_str());
  const auto epochs = static_cast<int64_t>(state.iterations()) * kDatagrams * kEpochsPerDatagram;
  state.SetItemsProcessed(epochs);
  state.counters["meas_per_s"] = benchmark::Counter(
      static_cast<double>(static_cast<int64_t>(state.iterations()) * per_pass), benchmark::Counter::kIsRate);
  state.counters["allocs_per_item"] = allocs;
}

void BM_WireJsonDecode(benchmark::State& state) {
  const Data d = make_data(static_cast<int>(state.range(0)));
  run_decode(state, [&](size_t g, Tally& t, serve::DecodeCounts& c) {
    serve::decode_json_lines(d.json[g], d.batch.anchors, Tally::sink, &t, c);
  });
}
BENCHMARK(BM_WireJsonDecode)->Arg(4)->Arg(8);

void BM_WireBinaryDecode(benchmark::State& state) {
  const Data d = make_data(static_cast<int>(state.range(0)));
  run_decode(state, [&](size_t g, Tally& t, serve::DecodeCounts& c) {
    serve::decode_binary(d.binary[g], d.batch.anchors, Tally::sink, &t, c);
  });
}
BENCHMARK(BM_WireBinaryDecode)->Arg(4)->Arg(8);

void BM_WireJsonEncode(benchmark::State& state) {
  const Data d = make_data(static_cast<int>(state.range(0)));
  size_t bytes = 0;
  for (auto _ : state)
    for (const auto& e : d.batch.epochs) bytes += serve::encode_json(e, true, d.batch.anchors).size();
  benchmark::DoNotOptimize(bytes);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(d.batch.epochs.size()));
}
BENCHMARK(BM_WireJsonEncode)->Arg(4)->Arg(8);

void BM_WireBinaryEncode(benchmark::State& state) {
  const Data d = make_data(static_cast<int>(state.range(0)));
  std::vector<uint8_t> buffer;
  buffer.reserve(serve::kMaxDatagram);
  for (auto _ : state) {
    serve::begin_binary(buffer);
    for (const auto& e : d.batch.epochs)
      if (!serve::append_binary(buffer, e, true)) serve::begin_binary(buffer);
    benchmark::DoNotOptimize(buffer.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(d.batch.epochs.size()));
}
BENCHMARK(BM_WireBinaryEncode)->Arg(4)->Arg(8);

}  // namespace

BENCHMARK_MAIN();
