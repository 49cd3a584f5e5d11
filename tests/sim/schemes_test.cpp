// Measurement schemes with the noise switched off give the geometry exactly; the TWR clock terms
// follow ranging-twr.md §6.1.
#include "rtls/sim/schemes.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rtls/core/constants.hpp"
#include "rtls/models/aoa_model.hpp"

namespace rtls::sim {
namespace {

constexpr double kC = kSpeedOfLightAir;

Scenario quiet_scenario(SchemeKind kind) {
  const char* yaml = R"(
anchors:
  - {id: a, position: [0, 0, 3], aoa: {azimuth_sigma_deg: 1, elevation_sigma_deg: 1}}
  - {id: b, position: [8, 0, 1]}
  - {id: c, position: [8, 6, 3], aoa: {azimuth_sigma_deg: 1, elevation_sigma_deg: 1}}
  - {id: d, position: [0, 6, 1]}
tags:
  - {id: t, trajectory: {kind: static, points: [[3, 2, 1.5]]}}
scheme: {kind: twr}
noise: {range: {sigma: 0, close_range: 0}, arrival_jitter: 0}
)";
  Scenario s = parse_scenario(yaml, "q.yaml");
  s.scheme.kind = kind;
  return s;
}

struct Fixture {
  explicit Fixture(SchemeKind kind) : s(quiet_scenario(kind)), prop(s, 1) {
    for (size_t i = 0; i < s.anchors.size(); ++i) anchor_clocks.emplace_back(s.anchors[i].clock, i);
    tag_clocks.emplace_back(s.tags[0].clock, 99);
  }
  SchemeContext ctx() { return {s, prop, anchor_clocks, tag_clocks, rng, &diag}; }
  Scenario s;
  Propagation prop;
  std::vector<Clock> anchor_clocks, tag_clocks;
  std::mt19937_64 rng{1};
  std::vector<RxDiagnostics> diag;
};

TEST(Schemes, TwrClockTerms) {
  const double d = 30.0, T = d / kC, eA = 10e-6, eB = -5e-6, tpB = 0.4e-3, tpA = 0.3e-3;
  EXPECT_NEAR(twr_clock_error(ranging::TwrMethod::kSs, d, eA, eB, tpB, tpA),
              (T * eA + 0.5 * (eA - eB) * tpB) * kC, 1e-12);
  EXPECT_NEAR(twr_clock_error(ranging::TwrMethod::kSds, d, eA, eB, tpB, tpA),
              (0.5 * T * (eA + eB) + 0.25 * (eA - eB) * (tpB - tpA)) * kC, 1e-12);
  EXPECT_NEAR(twr_clock_error(ranging::TwrMethod::kAltDs, d, eA, eB, tpB, tpA), 0.5 * T * (eA + eB) * kC,
              1e-15);
  // SS-TWR with 15 ppm of relative drift and 0.4 ms reply: ≈ 0.9 m — why SS needs drift correction.
  EXPECT_NEAR(twr_clock_error(ranging::TwrMethod::kSs, d, eA, eB, tpB, tpA), 0.9, 0.01);
}

TEST(Schemes, NoiselessTwrRoundGivesTheDistances) {
  Fixture f(SchemeKind::kTwr);
  auto ctx = f.ctx();
  const Vec3 p(3, 2, 1.5);
  const auto r = twr_round(ctx, 0, p, 0.0, {});
  ASSERT_EQ(r.size(), 4u);
  for (const auto& m : r)
    EXPECT_NEAR(m.range, (p - f.s.anchors[static_cast<size_t>(m.anchor)].position).norm(), 1e-9);
  EXPECT_EQ(f.diag.size(), 4u);
  EXPECT_EQ(f.diag[0].los, 1);
  EXPECT_NEAR(f.diag[0].rx_power - f.diag[0].fp_power, 4.12, 4.0);  // LOS: Δ₀ ≈ 4 dB
}

TEST(Schemes, CloseRangeBiasAndQuantisationReachTheRange) {
  Fixture f(SchemeKind::kTwr);
  f.s.noise.range.close_range = 0.75;
  f.s.noise.range.close_bias = 0.10;
  f.s.noise.range.close_sigma = 0.0;
  f.s.noise.range.quantisation = 0.001;
  auto ctx = f.ctx();
  const Vec3 p(0.3, 0.0, 3.0);  // 0.3 m from anchor a
  const auto r = twr_round(ctx, 0, p, 0.0, {});
  EXPECT_NEAR(r[0].range, 0.3 + 0.10 * (1 - 0.3 / 0.75), 0.0005 + 1e-12);
  EXPECT_DOUBLE_EQ(r[1].range, std::round(r[1].range * 1000.0) / 1000.0);
}

TEST(Schemes, NoiselessTdoaBlinkIsTheGeometryUpToTheTdc) {
  Fixture f(SchemeKind::kTdoa);
  f.s.sync.tdc_resolution = 25e-12;
  auto ctx = f.ctx();
  const Vec3 p(3, 2, 1.5);
  const auto m = tdoa_blink_at(ctx, 0, p, 0.0, {});
  ASSERT_EQ(m.size(), 3u);
  for (const auto& d : m) {
    EXPECT_EQ(d.anchor_a, 0);
    const double truth = (p - f.s.anchors[static_cast<size_t>(d.anchor_b)].position).norm() -
                         (p - f.s.anchors[0].position).norm();
    EXPECT_LE(std::abs(d.ddiff - truth), 0.5 * 25e-12 * kC + 1e-12);
    EXPECT_NEAR(d.sigma, std::sqrt(25e-12 * 25e-12 / 12.0) * kC, 1e-12);
  }
}

TEST(Schemes, AntennaDelayErrorAndBodyShiftTheArrival) {
  Fixture f(SchemeKind::kTdoa);
  f.s.anchors[1].antenna_delay_error = 100e-12;
  auto ctx = f.ctx();
  const Vec3 p(3, 2, 1.5);
  const auto m = tdoa_blink_at(ctx, 0, p, 0.0, {});
  const double truth = (p - f.s.anchors[1].position).norm() - (p - f.s.anchors[0].position).norm();
  EXPECT_NEAR(m[0].ddiff - truth, 100e-12 * kC, 1e-9);
  // A body on the line to anchor d lengthens that arrival only.
  const Vec3 d = f.s.anchors[3].position;
  Body body{Vec2(p.x() + 0.4 * (d.x() - p.x()) / (d - p).head<2>().norm(),
                 p.y() + 0.4 * (d.y() - p.y()) / (d - p).head<2>().norm()),
            0.2, 0.0, 1.8, 0};
  const auto blocked = tdoa_blink_at(ctx, 0, p, 0.0, std::vector<Body>{body});
  EXPECT_GT(blocked[2].ddiff - m[2].ddiff, 0.01);
  EXPECT_NEAR(blocked[1].ddiff, m[1].ddiff, 1e-9);
}

TEST(Schemes, SynchronisationDecidesWhatTheAnchorClocksDoToTdoa) {
  const Vec3 p(3, 2, 1.5);
  auto offset_of = [&](SyncKind kind, double t) {
    Fixture f(SchemeKind::kTdoa);
    f.s.sync = {kind, 0.0, 0.0, 1.0};
    f.anchor_clocks[1] = Clock({2e-9, 10.0, 0.0}, 1);  // anchor b: 2 ns off, 10 ppm fast
    auto ctx = f.ctx();
    const auto m = tdoa_blink_at(ctx, 0, p, t, {});
    const double truth = (p - f.s.anchors[1].position).norm() - (p - f.s.anchors[0].position).norm();
    return m[0].ddiff - truth;
  };
  EXPECT_NEAR(offset_of(SyncKind::kFibre, 3.4), 0.0, 1e-9);
  EXPECT_NEAR(offset_of(SyncKind::kWireless, 3.4), 10e-6 * 0.4 * kC, 1e-6);  // drift since the sync at 3.0 s
  EXPECT_NEAR(offset_of(SyncKind::kNone, 3.4), (2e-9 + 10e-6 * 3.4) * kC, 1e-6);
}

TEST(Schemes, NoiselessAoaIsTheDirection) {
  Fixture f(SchemeKind::kAoa);
  f.s.anchors[0].azimuth_sigma = f.s.anchors[0].elevation_sigma = 0.0;
  f.s.anchors[2].azimuth_sigma = f.s.anchors[2].elevation_sigma = 0.0;
  auto ctx = f.ctx();
  const Vec3 p(3, 2, 1.5);
  const auto m = aoa_set(ctx, 0, p, 0.0, {});
  ASSERT_EQ(m.size(), 2u);  // only a and c are AoA sensors
  for (const auto& a : m) {
    const auto pred = models::predict_aoa(p, f.s.anchors[static_cast<size_t>(a.sensor)].position);
    EXPECT_NEAR(a.azimuth, pred.value(0), 1e-12);
    EXPECT_NEAR(a.elevation, pred.value(1), 1e-12);
  }
}

TEST(Schemes, PacketLossAndSensitivity) {
  Fixture f(SchemeKind::kTwr);
  f.s.scheme.packet_loss = 0.25;
  auto ctx = f.ctx();
  int got = 0;
  for (int i = 0; i < 2000; ++i) got += static_cast<int>(twr_round(ctx, 0, {3, 2, 1.5}, 0.0, {}).size());
  EXPECT_NEAR(got / 8000.0, 0.75, 0.02);
  EXPECT_EQ(ctx.lost_packets, 8000 - got);
  f.s.scheme.packet_loss = 0.0;
  f.s.scheme.sensitivity_dbm = -60.0;  // stronger than anything at metres
  auto ctx2 = f.ctx();
  EXPECT_TRUE(twr_round(ctx2, 0, {3, 2, 1.5}, 0.0, {}).empty());
  EXPECT_EQ(ctx2.lost_weak, 4);
}

}  // namespace
}  // namespace rtls::sim
