// Tracking throughput: EKF (sequential scalar rows and batched) and UKF measurement updates with 8
// anchors, ranges (TOA) and TDOAs, 3D CV; plus the whole Tracker::process step (fix building
// included). Counters: updates_per_s = epochs of 8 rows per second; allocs_per_update from
// alloc_check.hpp over the timed loop.
//   build/bin/track_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <optional>
#include <random>

#include "alloc_check.hpp"
#include "rtls/track/kalman_update.hpp"
#include "rtls/track/motion_model.hpp"
#include "rtls/track/tracker.hpp"
#include "rtls/track/ukf.hpp"

namespace {

using namespace rtls;
using namespace rtls::track;

AnchorSet room() {
  return AnchorSet({{"0", {0, 0, 0.2}, 0},
                    {"1", {10, 0, 2.9}, 0},
                    {"2", {10, 8, 0.2}, 0},
                    {"3", {0, 8, 2.9}, 0},
                    {"4", {0, 0, 2.9}, 0},
                    {"5", {10, 0, 0.2}, 0},
                    {"6", {10, 8, 2.9}, 0},
                    {"7", {0, 8, 0.2}, 0}});
}

Epoch make_epoch(const AnchorSet& a, double t, bool tdoa, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 0.05);
  const Vec3 p(5 + 2 * std::cos(0.5 * t), 4 + 2 * std::sin(0.5 * t), 1.5);
  Epoch e;
  e.t = t;
  e.tag = "0";
  for (int i = 0; i < a.size(); ++i) {
    if (tdoa) {
      const int j = (i + 1) % a.size();
      e.tdoas.push_back(
          {i, j, (p - a.position(j)).norm() - (p - a.position(i)).norm() + n(rng), 0.05, 1.0, kNaN});
    } else {
      e.ranges.push_back({i, (p - a.position(i)).norm() + n(rng), 0.05, 1.0, kNaN});
    }
  }
  return e;
}

enum Kind { kEkfSeq, kEkfBatch, kUkf };

// predict + update of one epoch with the layer's pure functions (what a tag firmware would run).
void BM_Update(benchmark::State& st, Kind kind, bool tdoa) {
  const AnchorSet a = room();
  std::mt19937_64 rng(1);
  std::vector<ObsList> lists(64);
  for (int i = 0; i < 64; ++i) {
    const Epoch e = make_epoch(a, 0.1 * i, tdoa, rng);
    collect_observations(e, a, NoiseModel{}, lists[static_cast<size_t>(i)]);
  }
  MotionModel m;
  m.dims = 3;
  const TrackState s0 = initial_state(m, 0.0, Vec3(7, 4, 1.5), Mat3::Identity() * 0.01, 0.5, 0.0);
  TrackState s = s0;
  size_t k = 0;
  auto step = [&] {
    const ObsList& obs = lists[k++ % lists.size()];
    if (k % lists.size() == 0) s = s0;
    predict(s, m, 0.1);
    if (kind == kEkfSeq) {
      StateRow h(6);
      for (int i = 0; i < obs.n; ++i) {
        const auto pr = predict_obs(obs.rows[static_cast<size_t>(i)], a, s.position());
        h.setZero();
        h.head(3) = pr.jacobian;
        scalar_update(s, h, innovation(obs.rows[static_cast<size_t>(i)], pr.value), 0.0025);
      }
    } else if (kind == kEkfBatch) {
      ObsMat h = ObsMat::Zero(obs.n, 6);
      RowsVec nu(obs.n), r = RowsVec::Constant(obs.n, 0.0025);
      for (int i = 0; i < obs.n; ++i) {
        const auto pr = predict_obs(obs.rows[static_cast<size_t>(i)], a, s.position());
        h.row(i).head(3) = pr.jacobian;
        nu(i) = innovation(obs.rows[static_cast<size_t>(i)], pr.value);
      }
      batch_update(s, h, nu, r);
    } else {
      UnscentedPrediction up;
      unscented_predict(s, {}, a, obs.rows.data(), obs.n, up);
      bool use[kMaxRows];
      for (int i = 0; i < obs.n; ++i) use[i] = true;
      unscented_update(s, up, RowsVec::Constant(obs.n, 0.0025), use);
    }
  };
  for (int i = 0; i < 64; ++i) step();  // warm up
  rtls::bench::AllocationScope scope;
  for (auto _ : st) {
    step();
    benchmark::DoNotOptimize(s.x.data());
  }
  st.counters["updates_per_s"] =
      benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters["allocs_per_update"] = scope.per(static_cast<double>(st.iterations()));
}

// Times Tracker::process over the epochs (warm: the first `warm` untimed; a fresh tracker, untimed,
// when they run out) and reports the rate and the heap allocations per call.
void time_process(benchmark::State& st, const TrackerOptions& o, const AnchorSet& a,
                  const std::vector<Epoch>& epochs, size_t warm, const char* rate, const char* allocs) {
  std::optional<Tracker> tr;
  tr.emplace(o, a);
  size_t k = 0;
  while (k < warm) tr->process(epochs[k++]);
  rtls::bench::AllocationScope scope;
  for (auto _ : st) {
    if (k == epochs.size()) {
      st.PauseTiming();
      tr.emplace(o, a);
      k = 0;
      tr->process(epochs[k++]);
      st.ResumeTiming();
    }
    benchmark::DoNotOptimize(tr->process(epochs[k++]));
  }
  st.counters[rate] = benchmark::Counter(static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
  st.counters[allocs] = scope.per(static_cast<double>(st.iterations()));
}

// The full per-tag step: observations, duplicates, gate, robust weights, divergence window, Fix.
// learned = false: the plain filter (no learned noise, no honest covariance), for the side-by-side ratio.
void BM_TrackerProcess(benchmark::State& st, FilterKind f, bool tdoa, bool biases = false,
                       bool learned = true) {
  const AnchorSet a = room();
  std::mt19937_64 rng(1);
  std::vector<Epoch> epochs;
  for (int i = 0; i < 4096; ++i) epochs.push_back(make_epoch(a, 0.1 * i, tdoa, rng));
  TrackerOptions o;
  o.filter = f;
  o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;  // the ring of pairs is singular when correlated
  if (biases) o.bias = {0.2, 0.0};                     // 8 anchor bias states: a 14-element state
  o.adaptive.enabled = learned;
  o.honest.enabled = learned;
  time_process(st, o, a, epochs, 16, "epochs_per_s", "allocs_per_epoch");
}

// A (re)start: every epoch comes after a gap longer than max_gap, so each one re-initialises the track
// from the init method's one-shot fix. blocked: anchors 2 and 5 read 1.5 m long (the consensus then
// runs its exclusion search; clean epochs stop at its χ² test).
void BM_TrackerRestart(benchmark::State& st, Method init, bool blocked) {
  const AnchorSet a = room();
  std::mt19937_64 rng(1);
  std::vector<Epoch> epochs;
  for (int i = 0; i < 512; ++i) {
    Epoch e = make_epoch(a, 2.0 * i, false, rng);
    if (blocked) {
      e.ranges[2].range += 1.5;
      e.ranges[5].range += 1.5;
    }
    epochs.push_back(std::move(e));
  }
  TrackerOptions o;
  o.init_method = init;
  time_process(st, o, a, epochs, 4, "restarts_per_s", "allocs_per_restart");
}

BENCHMARK_CAPTURE(BM_Update, ekf_sequential_toa, kEkfSeq, false);
BENCHMARK_CAPTURE(BM_Update, ekf_batch_toa, kEkfBatch, false);
BENCHMARK_CAPTURE(BM_Update, ukf_toa, kUkf, false);
BENCHMARK_CAPTURE(BM_Update, ekf_sequential_tdoa, kEkfSeq, true);
BENCHMARK_CAPTURE(BM_Update, ekf_batch_tdoa, kEkfBatch, true);
BENCHMARK_CAPTURE(BM_Update, ukf_tdoa, kUkf, true);
BENCHMARK_CAPTURE(BM_TrackerProcess, ekf_toa, FilterKind::kEkf, false);
BENCHMARK_CAPTURE(BM_TrackerProcess, ukf_toa, FilterKind::kUkf, false);
BENCHMARK_CAPTURE(BM_TrackerProcess, ekf_tdoa, FilterKind::kEkf, true);
BENCHMARK_CAPTURE(BM_TrackerProcess, ekf_tdoa_plain, FilterKind::kEkf, true, false, false);
BENCHMARK_CAPTURE(BM_TrackerProcess, ekf_toa_plain, FilterKind::kEkf, false, false, false);
BENCHMARK_CAPTURE(BM_TrackerProcess, ukf_tdoa, FilterKind::kUkf, true);
BENCHMARK_CAPTURE(BM_TrackerProcess, ekf_tdoa_anchor_bias, FilterKind::kEkf, true, true);
BENCHMARK_CAPTURE(BM_TrackerProcess, ukf_tdoa_anchor_bias, FilterKind::kUkf, true, true);
BENCHMARK_CAPTURE(BM_TrackerRestart, robust_clean, Method::kRobust, false);
BENCHMARK_CAPTURE(BM_TrackerRestart, consensus_clean, Method::kConsensus, false);
BENCHMARK_CAPTURE(BM_TrackerRestart, robust_blocked, Method::kRobust, true);
BENCHMARK_CAPTURE(BM_TrackerRestart, consensus_blocked, Method::kConsensus, true);

}  // namespace

BENCHMARK_MAIN();
