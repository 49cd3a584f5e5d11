// The simulation driver against the papers: determinism, ALOHA, the fire-rescue Table 4 band, the
// Bielefeld body-blocking errors and the noise of the real static lab log.
#include "rtls/sim/simulate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/solve/solvers.hpp"
#include "support/test_support.hpp"

namespace rtls::sim {
namespace {

Scenario builtin(const std::string& name) {
  return load_scenario(test::source_dir() / "scenarios" / (name + ".yaml"));
}

bool same(const SimOutput& a, const SimOutput& b) {
  if (a.epochs.size() != b.epochs.size() || a.diagnostics.size() != b.diagnostics.size()) return false;
  for (size_t i = 0; i < a.epochs.size(); ++i) {
    const Epoch &x = a.epochs[i], &y = b.epochs[i];
    if (x.t != y.t || x.tag != y.tag || x.tdoas.size() != y.tdoas.size() ||
        x.ranges.size() != y.ranges.size())
      return false;
    for (size_t k = 0; k < x.tdoas.size(); ++k)
      if (x.tdoas[k].ddiff != y.tdoas[k].ddiff) return false;
    for (size_t k = 0; k < x.ranges.size(); ++k)
      if (x.ranges[k].range != y.ranges[k].range) return false;
  }
  for (size_t i = 0; i < a.diagnostics.size(); ++i)
    if (a.diagnostics[i].fp_power != b.diagnostics[i].fp_power) return false;
  return true;
}

TEST(Simulate, SameSeedSameOutputOtherSeedOtherOutput) {
  const Scenario s = builtin("fire-rescue-env5");
  const SimOutput a = simulate(s, {7, 0.0, {}}), b = simulate(s, {7, 0.0, {}}), c = simulate(s, {8, 0.0, {}});
  EXPECT_TRUE(same(a, b));
  EXPECT_FALSE(same(a, c));
  EXPECT_EQ(a.truth.size(), static_cast<size_t>(a.counts.scheduled));
}

TEST(Simulate, SurveyErrorGoesToTheAnchorFileAndTheAntennaOffsetToTheSignals) {
  // Noise-free TDOA: the differences are the geometry of the true anchors and the antenna, the
  // anchor file carries the surveyed positions, truth the tag's reference point.
  const Scenario s = parse_scenario(R"(
anchors:
  - {id: a, position: [0, 0, 3], survey_error: [0, 0, -0.05]}
  - {id: b, position: [8, 0, 1], survey_error: [0.09, 0, 0]}
  - {id: c, position: [8, 6, 3]}
  - {id: d, position: [0, 6, 1]}
tags:
  - {id: t, trajectory: {kind: static, points: [[3, 2, 1.5]]}, antenna_offset: [0, 0, 0.08]}
scheme: {kind: tdoa, rate: 2, packet_loss: 0}
sync: {kind: fibre, tdc_resolution: 0, jitter: 0}
noise: {arrival_jitter: 0}
duration: 2
)",
                                    "survey.yaml");
  const SimOutput r = simulate(s, {1, 0.0, {}});
  EXPECT_LT((r.anchors.position(0) - Vec3(0, 0, 2.95)).norm(), 1e-12);
  EXPECT_LT((r.anchors.position(1) - Vec3(8.09, 0, 1)).norm(), 1e-12);
  EXPECT_EQ(r.anchors.position(2), Vec3(8, 6, 3));
  ASSERT_FALSE(r.truth.empty());
  EXPECT_EQ(r.truth[0].p, Vec3(3, 2, 1.5));
  const Vec3 antenna(3, 2, 1.58);
  ASSERT_FALSE(r.epochs.empty());
  for (const Epoch& e : r.epochs) {
    ASSERT_EQ(e.tdoas.size(), 3u);
    for (const TdoaMeas& m : e.tdoas) {
      const Vec3 a = s.anchors[static_cast<size_t>(m.anchor_a)].position;
      const Vec3 b = s.anchors[static_cast<size_t>(m.anchor_b)].position;
      EXPECT_NEAR(m.ddiff, (antenna - b).norm() - (antenna - a).norm(), 1e-9);
    }
  }
}

TEST(Simulate, AlohaCollisionsFollowThePureAlohaRate) {
  // 20 tags blinking at 10 Hz with 1 ms frames, fully random phases: a blink survives when no other
  // blink starts within ±τ, P = exp(−2·G), G = (N − 1)·rate·τ = 0.19 → 31.6 % collide.
  Scenario s = builtin("fire-rescue");
  s.tags.resize(20, s.tags[0]);
  for (size_t k = 0; k < s.tags.size(); ++k) s.tags[k].id = "T" + std::to_string(k);
  s.scheme.rate = 10.0;
  s.scheme.frame_duration = 1e-3;
  s.scheme.blink_jitter = 1.0;
  const SimOutput r = simulate(s, {3, 20.0, {}});
  const double collided = static_cast<double>(r.counts.collided) / r.counts.scheduled;
  EXPECT_NEAR(collided, 1.0 - std::exp(-2.0 * 19 * 10.0 * 1e-3), 0.03);
  EXPECT_EQ(r.epochs.size() + static_cast<size_t>(r.counts.collided + r.counts.empty),
            static_cast<size_t>(r.counts.scheduled));
}

// Table 4 protocol: the mean of a point's 20 fixes against the true point ("MRSE" in the paper).
std::map<std::string, double> fire_rescue_errors(const std::string& name, uint64_t seed) {
  const Scenario s = builtin(name);
  const SimOutput r = simulate(s, {seed, 0.0, {}});
  std::map<std::string, Vec3> sum;
  std::map<std::string, int> n;
  for (const Epoch& e : r.epochs) {
    const SolveResult f = solve(Method::kChan, r.anchors, e.view(), {});
    if (f.status != SolveStatus::kOk) continue;
    sum.try_emplace(e.tag, Vec3::Zero()).first->second += f.p;
    ++n[e.tag];
  }
  std::map<std::string, double> err;
  for (const TagSpec& t : s.tags) {
    EXPECT_GE(n[t.id], 18) << name << " " << t.id;
    err[t.id] = (sum[t.id] / n[t.id] - t.trajectory.points[0]).norm();
  }
  return err;
}

TEST(Simulate, FireRescueReproducesTheTable4Band) {
  // Mean over seeds 1–5 of each point's error (docs/simulation.md §Fire-rescue, Table 4; measured
  // I 0.074 0.071 0.122 0.097, II 0.072 0.070 0.112 0.091, III 0.074 0.071 0.107 0.127,
  // IV 0.102 0.147 0.160 0.174, V 0.104 0.147 0.146 0.171). Paper: every point 0.071 … 0.181 m.
  const std::vector<std::string> envs = {"fire-rescue", "fire-rescue-env2", "fire-rescue-env3",
                                         "fire-rescue-env4", "fire-rescue-env5"};
  constexpr uint64_t kSeeds = 5;
  std::map<std::string, std::map<std::string, double>> point;  // env → tag → mean error
  std::map<std::string, double> mean, by_tag;
  for (const std::string& env : envs) {
    for (uint64_t seed = 1; seed <= kSeeds; ++seed)
      for (const auto& [tag, v] : fire_rescue_errors(env, seed))
        point[env][tag] += v / static_cast<double>(kSeeds);
    for (const auto& [tag, v] : point[env]) {
      // The paper's band, with a 6 mm margin (the lowest point is 0.070).
      EXPECT_GT(v, 0.065) << env << " " << tag;
      EXPECT_LT(v, 0.187) << env << " " << tag;
      mean[env] += v / 4.0;
      by_tag[tag] += v / static_cast<double>(envs.size());
    }
    // Higher points are worse: the two upper points against the two lower ones.
    const auto& e = point[env];
    EXPECT_GT(0.5 * (e.at("P3") + e.at("P4")), 0.5 * (e.at("P1") + e.at("P2")) + 0.025) << env;
  }
  // Environment means: paper I–III 0.081–0.089, IV 0.154, V 0.139.
  for (const char* env : {"fire-rescue", "fire-rescue-env2", "fire-rescue-env3"}) {
    EXPECT_GT(mean[env], 0.080) << env;
    EXPECT_LT(mean[env], 0.100) << env;
  }
  for (const char* env : {"fire-rescue-env4", "fire-rescue-env5"}) {
    EXPECT_GT(mean[env], 0.135) << env;
    EXPECT_LT(mean[env], 0.160) << env;
    for (const char* basic : {"fire-rescue", "fire-rescue-env2", "fire-rescue-env3"})
      EXPECT_GT(mean[env], mean[basic] + 0.04) << env << " vs " << basic;
    // With impenetrable blocks the error grows point by point (in V, P2 ≈ P3: its blocks move).
    EXPECT_LT(point[env]["P1"], point[env]["P2"]) << env;
    EXPECT_LT(point[env]["P1"], point[env]["P3"]) << env;
    EXPECT_LT(point[env]["P2"], point[env]["P4"]) << env;
    EXPECT_LT(point[env]["P3"], point[env]["P4"]) << env;
  }
  EXPECT_LT(point["fire-rescue-env4"]["P2"], point["fire-rescue-env4"]["P3"]);
  // Averaged over the environments: P1 < P2, and P3, P4 above P2 (measured 0.085 0.101 0.129 0.132).
  EXPECT_LT(by_tag["P1"], by_tag["P2"]);
  EXPECT_LT(by_tag["P2"] + 0.02, by_tag["P4"]);
  EXPECT_LT(by_tag["P2"] + 0.02, by_tag["P3"]);
}

TEST(Simulate, SportsHallBodyBlockingLengthensRangesByTheDissertationsAmount) {
  const Scenario s = builtin("sports-hall-20x20");
  const SimOutput r = simulate(s, {1, 0.0, {}});
  std::vector<double> blocked, clear;
  size_t d = 0;
  for (size_t i = 0; i < r.epochs.size(); ++i) {
    const Epoch& e = r.epochs[i];
    const auto it =
        std::find_if(r.truth.begin(), r.truth.end(), [&](const TruthSample& x) { return x.t == e.t; });
    ASSERT_NE(it, r.truth.end());
    for (const RangeMeas& m : e.ranges) {
      const RxDiagnostics& diag = r.diagnostics[d++];
      ASSERT_EQ(diag.anchor, r.anchors[m.anchor].id);
      const double err = m.range - (it->p - r.anchors.position(m.anchor)).norm();
      (diag.los ? clear : blocked).push_back(err);
    }
  }
  ASSERT_GT(blocked.size(), clear.size() / 10);  // the runner blocks some anchor most of the time
  std::sort(blocked.begin(), blocked.end());
  std::sort(clear.begin(), clear.end());
  auto q = [](const std::vector<double>& v, double p) {
    return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
  };
  // Dissertation: +0.1 … +1.6 m when the body blocks; a few cm otherwise.
  EXPECT_GT(q(blocked, 0.10), 0.08);
  EXPECT_LT(q(blocked, 0.90), 1.6);
  EXPECT_GT(q(blocked, 0.5), 0.2);
  EXPECT_LT(q(blocked, 0.5), 0.8);
  EXPECT_LT(std::abs(q(clear, 0.5)), 0.01);
  EXPECT_LT(q(clear, 0.95) - q(clear, 0.05), 0.10);
}

// Errors about each anchor's median, pooled: the noise shape without the pose-dependent offsets.
std::vector<double> centred(const std::map<int, std::vector<double>>& per_anchor) {
  std::vector<double> out;
  for (auto [a, v] : per_anchor) {
    std::sort(v.begin(), v.end());
    const double med = v[v.size() / 2];
    for (double x : v) out.push_back(x - med);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Simulate, BielefeldLabStaticNoiseIsLikeTheReal4vnmLog) {
  const auto data = test::shared_data();
  if (data.empty() || !std::filesystem::exists(data / "bielefeld-twr/lab/4vnm.ranges.csv"))
    GTEST_SKIP() << "shared data not available";
  io::Diagnostics diag;
  const AnchorSet anchors = io::read_anchors(data / "bielefeld-twr/lab/anchors.csv", diag);
  const auto records = io::read_measurements(data / "bielefeld-twr/lab/4vnm.ranges.csv", anchors, diag);
  std::map<int, std::vector<double>> real_by_anchor, sim_by_anchor;
  for (const auto& rec : records)
    if (const auto* m = rec.range()) real_by_anchor[m->anchor].push_back(m->range);

  const SimOutput r = simulate(builtin("bielefeld-lab"), {1, 0.0, {}});
  for (const Epoch& e : r.epochs)
    if (e.tag == "static")
      for (const RangeMeas& m : e.ranges) sim_by_anchor[m.anchor].push_back(m.range);
  const auto real = centred(real_by_anchor), sim = centred(sim_by_anchor);
  ASSERT_GT(real.size(), 9000u);
  ASSERT_GT(sim.size(), 9000u);
  auto q = [](const std::vector<double>& v, double p) {
    return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
  };
  for (double p : {0.05, 0.25, 0.75, 0.95})  // quantile bands, measured gaps ≤ 4 mm (docs/simulation.md)
    EXPECT_NEAR(q(sim, p), q(real, p), 0.008) << "quantile " << p;
  // Two-sample Kolmogorov–Smirnov distance of the centred histograms (both logged in whole mm).
  double ks = 0.0;
  for (double x = -0.08; x <= 0.08; x += 0.0005) {
    const double fr = static_cast<double>(std::upper_bound(real.begin(), real.end(), x) - real.begin()) /
                      static_cast<double>(real.size());
    const double fs = static_cast<double>(std::upper_bound(sim.begin(), sim.end(), x) - sim.begin()) /
                      static_cast<double>(sim.size());
    ks = std::max(ks, std::abs(fr - fs));
  }
  EXPECT_LT(ks, 0.12);
}

}  // namespace
}  // namespace rtls::sim
