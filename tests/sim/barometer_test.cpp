// A tag's barometer in the simulator: one height per epoch at the antenna's z plus the configured
// bias and white noise; none without a barometer (existing scenarios are unchanged); bad settings are
// refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rtls/sim/simulate.hpp"

namespace rtls::sim {
namespace {

std::string scenario(const std::string& barometer) {
  return R"(
name: baro
duration: 60
seed: 4
site: {volume: {min: [0, 0, 0], max: [10, 8, 3]}}
anchors:
  - {id: "0", position: [0, 0, 2.9]}
  - {id: "1", position: [10, 0, 2.8]}
  - {id: "2", position: [10, 8, 2.9]}
  - {id: "3", position: [0, 8, 2.8]}
tags:
  - id: T
    trajectory: {kind: static, points: [[4, 3, 1.1]]}
)" + barometer +
         R"(
scheme: {kind: twr, rate: 10.0}
)";
}

TEST(Barometer, OneHeightPerEpochWithTheConfiguredBiasAndNoise) {
  const Scenario s = parse_scenario(scenario("    barometer: {sigma: 0.2, bias: 0.5}"), "baro.yaml");
  const SimOutput out = simulate(s, SimOptions{});
  ASSERT_GT(out.epochs.size(), 500u);
  double sum = 0, sq = 0;
  for (const Epoch& e : out.epochs) {
    ASSERT_EQ(e.heights.size(), 1u);
    EXPECT_EQ(e.heights[0].sigma, 0.2);
    sum += e.heights[0].z - 1.1;
  }
  const double n = static_cast<double>(out.epochs.size());
  const double mean = sum / n;
  for (const Epoch& e : out.epochs) sq += (e.heights[0].z - 1.1 - mean) * (e.heights[0].z - 1.1 - mean);
  EXPECT_NEAR(mean, 0.5, 4 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sq / (n - 1)), 0.2, 0.02);
}

TEST(Barometer, NoBarometerNoHeightsAndBadSettingsAreRefused) {
  const SimOutput out = simulate(parse_scenario(scenario(""), "baro.yaml"), SimOptions{});
  ASSERT_FALSE(out.epochs.empty());
  for (const Epoch& e : out.epochs) EXPECT_TRUE(e.heights.empty());
  EXPECT_THROW(parse_scenario(scenario("    barometer: {sigma: -1}"), "baro.yaml"), ScenarioError);
  EXPECT_THROW(parse_scenario(scenario("    barometer: {sigma: 0.1, drift: 3}"), "baro.yaml"), ScenarioError);
}

}  // namespace
}  // namespace rtls::sim
