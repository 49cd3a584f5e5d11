// Every noise model: exact values where the model is deterministic, Monte Carlo moments otherwise.
#include "rtls/sim/noise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rtls/sim/materials.hpp"

namespace rtls::sim {
namespace {

TEST(Noise, DistanceDependentSigma) {
  RangeNoise n;
  n.sigma = 0.01;
  n.sigma_per_m = 0.004;
  EXPECT_DOUBLE_EQ(range_sigma(n, 0.0), 0.01);
  EXPECT_DOUBLE_EQ(range_sigma(n, 5.0), 0.03);
}

TEST(Noise, CloseRangeBiasFallsLinearlyToZeroAtTheLimit) {
  RangeNoise n;  // d_c = 0.75, b_c = 0.10, s_c = 0.05
  EXPECT_DOUBLE_EQ(close_range_bias(n, 0.0), 0.10);
  EXPECT_NEAR(close_range_bias(n, 0.375), 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(close_range_bias(n, 0.75), 0.0);
  EXPECT_DOUBLE_EQ(close_range_bias(n, 3.0), 0.0);
  EXPECT_NEAR(close_range_sigma(n, 0.25), 0.05 * (2.0 / 3.0), 1e-15);
  n.close_range = 0.0;
  EXPECT_DOUBLE_EQ(close_range_bias(n, 0.1), 0.0);
}

TEST(Noise, MultipathSpikesHaveTheirProbabilityAndMean) {
  RangeNoise n;
  n.multipath_probability = 0.2;
  n.multipath_scale = 0.3;
  std::mt19937_64 rng(7);
  int hits = 0;
  double sum = 0.0;
  const int trials = 20000;
  for (int i = 0; i < trials; ++i) {
    const double s = multipath_spike(n, rng);
    ASSERT_GE(s, 0.0);
    if (s > 0.0) ++hits, sum += s;
  }
  // Binomial σ of the rate: sqrt(0.2·0.8/20000) = 0.0028; exponential mean σ: 0.3/sqrt(4000) = 0.0047.
  EXPECT_NEAR(static_cast<double>(hits) / trials, 0.2, 0.012);
  EXPECT_NEAR(sum / hits, 0.3, 0.02);
  n.multipath_probability = 0.0;
  EXPECT_EQ(multipath_spike(n, rng), 0.0);
}

TEST(Noise, Quantisation) {
  EXPECT_DOUBLE_EQ(quantise(1.2344, 0.001), 1.234);
  EXPECT_DOUBLE_EQ(quantise(1.2346, 0.001), 1.235);
  EXPECT_DOUBLE_EQ(quantise(37e-12, 25e-12), 25e-12);
  EXPECT_DOUBLE_EQ(quantise(0.123456, 0.0), 0.123456);
}

TEST(Noise, HashedNormalIsDeterministicAndStandard) {
  EXPECT_EQ(hashed_normal(1, 2, 3, 4), hashed_normal(1, 2, 3, 4));
  EXPECT_NE(hashed_normal(1, 2, 3, 4), hashed_normal(1, 2, 3, 5));
  double s = 0, s2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = hashed_normal(99, static_cast<uint64_t>(i), 0, 0);
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.03);
  EXPECT_NEAR(s2 / n, 1.0, 0.04);
}

TEST(Noise, GlassExcessIsItsRefractiveExcessTimesThePathLength) {
  const auto& m = default_materials();
  std::vector<Material> mats = {*find_material(m, "glass")};
  mats[0].excess_jitter = 0.0;
  std::vector<Crossing> c = {{0, 0, 0.01}, {1, 0, 0.02}};
  std::mt19937_64 rng(1);
  EXPECT_NEAR(nlos_excess(c, mats, 1, 1, rng), 1.5 * 0.03, 1e-15);
  EXPECT_NEAR(nlos_attenuation(c, mats), 4.0, 1e-12);
  EXPECT_EQ(nlos_excess({}, mats, 1, 1, rng), 0.0);
}

TEST(Noise, RefractedSlabExcessFollowsSnell) {
  // t·(sqrt(n² − sin²θ) − cos θ): (n − 1)·t at normal incidence, t·sqrt(n² − 1) at grazing incidence.
  EXPECT_NEAR(refracted_slab_excess(2.5, 0.01, 1.0), 0.015, 1e-15);
  EXPECT_NEAR(refracted_slab_excess(2.5, 0.01, 0.0), 0.01 * std::sqrt(5.25), 1e-15);
  EXPECT_NEAR(refracted_slab_excess(2.5, 0.01, 0.5), 0.01 * (std::sqrt(5.5) - 0.5), 1e-15);  // θ = 60°
  // The straight chord would give 1.5·t/cos θ = 0.15 m at cos θ = 0.1; the refracted ray 0.022 m.
  EXPECT_NEAR(refracted_slab_excess(2.5, 0.01, 0.1), 0.01 * (std::sqrt(5.26) - 0.1), 1e-15);
}

TEST(Noise, RefractionMaterialUsesTheSlabFormulaOnlyThroughParallelFaces) {
  std::vector<Material> mats = {*find_material(default_materials(), "glass")};
  mats[0].excess_jitter = 0.0;
  mats[0].refraction = true;
  // A 1 cm pane crossed at cos θ = 0.5 (chord 2 cm), and a corner clip of 3 mm (no thickness).
  const std::vector<Crossing> c = {{0, 0, 0.02, 0.01, 0.5}, {1, 0, 0.003}};
  std::mt19937_64 rng(1);
  EXPECT_NEAR(nlos_excess(c, mats, 1, 1, rng), 0.01 * (std::sqrt(5.5) - 0.5) + 1.5 * 0.003, 1e-15);
  mats[0].refraction = false;
  EXPECT_NEAR(nlos_excess(c, mats, 1, 1, rng), 1.5 * 0.023, 1e-15);
}

TEST(Noise, HumanBodyExcessIsPersistentPerLinkAndInTheDissertationsRange) {
  std::vector<Material> mats = {*find_material(default_materials(), "human")};
  mats[0].excess_jitter = mats[0].excess_jitter_rel = 0.0;  // persistent part only
  const std::vector<Crossing> c = {{-1, 0, 0.4}};
  std::mt19937_64 rng(3);
  EXPECT_EQ(nlos_excess(c, mats, 5, 42, rng), nlos_excess(c, mats, 5, 42, rng));
  std::vector<double> x;
  for (uint64_t link = 0; link < 4000; ++link) x.push_back(nlos_excess(c, mats, 5, link, rng));
  std::sort(x.begin(), x.end());
  EXPECT_NEAR(x[x.size() / 2], 0.35, 0.03);  // median = excess_median
  EXPECT_GT(x[x.size() / 20], 0.08);         // 5 %: 0.35·e^(−1.645·0.75) = 0.10
  EXPECT_LT(x[x.size() * 95 / 100], 1.6);    // 95 %: 0.35·e^(1.645·0.75) = 1.20
}

TEST(Materials, DefaultsCoverTheIssuesMaterials) {
  for (const char* name : {"glass", "wood", "concrete", "metal", "human"})
    EXPECT_TRUE(find_material(default_materials(), name).has_value()) << name;
  EXPECT_FALSE(find_material(default_materials(), "cheese").has_value());
}

}  // namespace
}  // namespace rtls::sim
