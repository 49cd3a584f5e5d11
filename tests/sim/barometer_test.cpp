// A tag's barometer in the simulator: one height per epoch at the antenna's z plus the configured
// bias and white noise; none without a barometer (existing scenarios are unchanged); bad settings are
// refused naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rtls/sim/simulate.hpp"
#include "support/baro_scenario.hpp"

namespace rtls::sim {
namespace {

std::string scenario(const std::string& barometer) { return test::baro_scenario(60, 4, barometer); }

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
