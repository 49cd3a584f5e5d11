// The whole arrival → TDOA chain on simulated raw 40-bit stamps: drifting, offset anchor clocks that
// wrap several times, antenna delays, lost packets and out-of-order delivery.
#include "rtls/ranging/tdoa_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/ranging/arrival_sim.hpp"
#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::ranging {
namespace {

constexpr double kC = kSpeedOfLightVacuum;

struct Scenario {
  AnchorSet anchors;
  std::vector<AnchorClock> clocks;
  std::vector<Vec3> tag;
  ArrivalSimOptions sim;  // 40 s (> 2 wraps of the 40-bit counter), 10 Hz sync, 20 Hz blinks, 100 ps
};

Scenario make_scenario(uint64_t seed) {
  Scenario s;
  s.anchors = AnchorSet({{"R", Vec3(0, 0, 3), 160e-9},
                         {"B", Vec3(20, 0, 3), 150e-9},
                         {"C", Vec3(20, 15, 3), 155e-9},
                         {"D", Vec3(0, 15, 3), 158e-9},
                         {"E", Vec3(10, 7, 0.2), 149e-9}});
  s.clocks = random_clocks(s.anchors.size(), 20e-6, seed);
  s.tag = {Vec3(5, 5, 1), Vec3(14, 9, 1.5)};
  s.sim.duration = 40.0;
  s.sim.seed = seed + 1000;
  return s;
}

std::vector<RawArrival> simulate(const Scenario& s) {
  return simulate_arrivals(s.anchors, s.clocks, s.tag, s.sim);
}

struct Result {
  int blinks = 0;
  double sq = 0;
  int n = 0;
  double rms() const { return std::sqrt(sq / n); }
};

Result run(const Scenario& s, const std::vector<RawArrival>& events, TdoaPipeline& p) {
  Result r;
  const auto sink = [&](const TdoaBlink& b) {
    ++r.blinks;
    const Vec3& x = s.tag[static_cast<size_t>(b.tag)];
    for (int i = 0; i < b.count; ++i) {
      const TdoaMeas& m = b.tdoas[static_cast<size_t>(i)];
      const double truth =
          (x - s.anchors.position(m.anchor_b)).norm() - (x - s.anchors.position(m.anchor_a)).norm();
      r.sq += (m.ddiff - truth) * (m.ddiff - truth);
      ++r.n;
    }
  };
  for (const auto& e : events) p.push(e, sink);
  p.finish(sink);
  return r;
}

TEST(TdoaPipeline, WirelessSyncGivesTdoaErrorsAtTheTimestampNoiseLevel) {
  const Scenario s = make_scenario(1);
  const auto events = simulate(s);
  TdoaPipelineOptions o;
  o.reference = 0;
  TdoaPipeline p(s.anchors, o);
  const Result r = run(s, events, p);
  // Each difference carries two receptions' noise: √2·σ·c ≈ 4.24 cm. The clock part must not add
  // noticeably (≤ 10 %), across more than two wraps of every counter.
  const double noise_only = std::sqrt(2.0) * s.sim.rx_noise * kC;
  RecordProperty("tdoa_rms_mm", std::to_string(r.rms() * 1e3));
  RecordProperty("noise_only_mm", std::to_string(noise_only * 1e3));
  EXPECT_LT(r.rms(), 1.1 * noise_only) << r.rms();
  EXPECT_GT(r.rms(), 0.9 * noise_only);
  // 800 blinks per tag; the first second has no usable sync yet (two syncs needed).
  EXPECT_GT(r.blinks, 2 * 800 - 2 * 25);
  EXPECT_EQ(p.assembly_stats().duplicates, 0u);
  EXPECT_EQ(p.gate_stats().exceeds_baseline, 0u);  // noise of 4 cm never crosses a baseline
  EXPECT_EQ(p.gate_stats().invalid, 0u);
  EXPECT_GT(p.sync_stats().arrivals_stale, 0u);  // the start-up blinks
  EXPECT_LT(p.sync_stats().arrivals_stale, 60u);
}

TEST(TdoaPipeline, LostPacketsAndOutOfOrderDeliveryCostOnlyTheLostData) {
  Scenario s = make_scenario(3);
  s.sim.loss = 0.1;
  s.sim.latency = 0.003;
  const auto events = simulate(s);
  TdoaPipelineOptions o;
  o.assembly.hold = 0.004;
  TdoaPipeline p(s.anchors, o);
  const Result r = run(s, events, p);
  RecordProperty("tdoa_rms_mm", std::to_string(r.rms() * 1e3));
  RecordProperty("blinks", r.blinks);
  EXPECT_LT(r.rms(), 1.15 * std::sqrt(2.0) * s.sim.rx_noise * kC) << r.rms();
  EXPECT_EQ(p.assembly_stats().late, 0u);
  EXPECT_GT(p.stats().fallback_reference, 0u);  // R itself missed some blinks
  // 5 anchors, 10 % loss: ≈ 0.8 % of blinks have fewer than 3 arrivals.
  EXPECT_GT(r.blinks, static_cast<int>(0.97 * 1600) - 50);
  EXPECT_GT(p.assembly_stats().too_few_anchors, 0u);
}

TEST(TdoaPipeline, WithoutSyncPacketsEveryArrivalIsStale) {
  const Scenario s = make_scenario(5);
  auto events = simulate(s);
  std::erase_if(events, [](const RawArrival& e) { return e.kind == RawArrival::Kind::kSync; });
  TdoaPipelineOptions o;
  TdoaPipeline p(s.anchors, o);
  const Result r = run(s, events, p);
  EXPECT_EQ(r.blinks, 0);  // only the reference's own arrivals survive: too few per blink
  EXPECT_EQ(p.sync_stats().arrivals_converted, 1600u);
}

TEST(TdoaPipeline, WiredModeUsesTheCommonClockAndIgnoresSync) {
  Scenario s = make_scenario(7);
  s.sim.common_clock = true;
  const auto events = simulate(s);
  TdoaPipelineOptions o;
  o.sync = SyncMode::kWired;
  TdoaPipeline p(s.anchors, o);
  const Result r = run(s, events, p);
  EXPECT_EQ(r.blinks, 1600);
  EXPECT_NEAR(r.rms(), std::sqrt(2.0) * s.sim.rx_noise * kC, 0.1 * std::sqrt(2.0) * s.sim.rx_noise * kC);
  EXPECT_EQ(p.sync_stats().syncs, 0u);
}

TEST(TdoaPipeline, ForeignSyncAndBadIndicesAreCounted) {
  const Scenario s = make_scenario(9);
  TdoaPipeline p(s.anchors, {});
  const auto sink = [](const TdoaBlink&) {};
  p.push({RawArrival::Kind::kSync, 2, 1, 0, 100, 200}, sink);  // from B, not the reference R
  p.push({RawArrival::Kind::kBlink, 9, 0, 0, 100, 0}, sink);
  p.push({RawArrival::Kind::kBlink, 1, 0, 0, kDwWrap, 0}, sink);
  EXPECT_EQ(p.stats().foreign_sync, 1u);
  EXPECT_EQ(p.stats().invalid, 2u);
  TdoaPipelineOptions bad;
  bad.reference = 5;
  EXPECT_THROW(TdoaPipeline(s.anchors, bad), std::invalid_argument);
}

}  // namespace
}  // namespace rtls::ranging
