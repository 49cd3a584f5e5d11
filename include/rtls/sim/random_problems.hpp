// Reproducible batches of one-shot positioning problems for benchmarks and comparisons: N anchors spread
// over the corners and edges of a 20 × 16 × 4 m hall, tags uniform inside, Gaussian noise.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::sim {

enum class MeasurementKind { kToa, kTdoa, kAoa };

struct ProblemBatch {
  AnchorSet anchors;
  std::vector<Epoch> epochs;
  std::vector<Vec3> truth;
};

struct ProblemOptions {
  double range_sigma = 0.05;    ///< m (TOA), per arrival (TDOA)
  double angle_sigma = 0.0087;  ///< rad (AoA), ≈ 0.5°
};

/// Deterministic anchor layout with n anchors (n ≥ 3), alternating low and high mounting heights.
AnchorSet hall_anchors(int n);

ProblemBatch random_problems(MeasurementKind kind, int n_anchors, int count, uint64_t seed,
                             const ProblemOptions& options = {});

}  // namespace rtls::sim
