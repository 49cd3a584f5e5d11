// The simulation driver: runs a scenario for a duration with an explicit seed and returns everything a
// real installation would log (anchors, measurement epochs, inter-anchor ranges, receive diagnostics)
// plus the truth. Deterministic: the same scenario, seed and duration give the same output, bit for
// bit. The CLI (`rtls simulate`) writes the result with the io writers, so that rtls solve / eval read
// simulated and recorded data alike.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/inter_anchor.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/core/rx_diagnostics.hpp"
#include "rtls/sim/scenario.hpp"

namespace rtls::sim {

struct TruthSample {
  double t = 0.0;
  std::string tag;
  Vec3 p = Vec3::Zero();
};

struct SimCounts {
  int scheduled = 0;  ///< rounds / blinks / angle sets scheduled
  int collided = 0;   ///< blinks lost to ALOHA collisions
  int empty = 0;      ///< scheduled, but no measurement survived
  int lost_packets = 0;
  int lost_weak = 0;
};

struct SimOutput {
  AnchorSet anchors;          ///< ids, positions as surveyed (with the scenario's survey_error) and delays
  AnchorSet true_anchors;     ///< the same anchors where they really are (no survey error): the truth
                              ///< a calibration is scored against
  std::vector<Epoch> epochs;  ///< in time order; one per round / blink / angle set that produced data
  std::vector<TruthSample> truth;  ///< the true position of the tag at every scheduled epoch
  std::vector<RxDiagnostics> diagnostics;
  std::vector<InterAnchorRange> inter_anchor;
  /// One per inter-anchor range, in the same order: tag = the initiating anchor (a), anchor = b.
  std::vector<RxDiagnostics> inter_anchor_diagnostics;
  SimCounts counts;
};

struct SimOptions {
  uint64_t seed = 1;
  double duration = 0.0;                 ///< s; ≤ 0 = the scenario's duration
  std::function<void(double)> progress;  ///< called with the fraction done (0 … 1), may be empty
};

SimOutput simulate(const Scenario& scenario, const SimOptions& options);

}  // namespace rtls::sim
