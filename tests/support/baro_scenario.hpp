// The barometer test site, shared by the simulator's and the CLI's height tests: four ceiling anchors
// (z 2.8 … 2.9 m, so ranges observe the tag's height poorly), a static tag at (4, 3, 1.1), TWR at 10 Hz.
#pragma once

#include <string>

namespace rtls::test {

/// `barometer` is the tag's barometer line, e.g. "    barometer: {sigma: 0.2}" (empty: none).
inline std::string baro_scenario(double duration, int seed, const std::string& barometer) {
  return "name: baro\nduration: " + std::to_string(duration) + "\nseed: " + std::to_string(seed) + R"(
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

}  // namespace rtls::test
