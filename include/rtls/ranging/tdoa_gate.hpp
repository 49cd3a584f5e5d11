// Physical plausibility of a range difference before it leaves the ranging layer (the two hard checks
// of Bitcraze's outlierFilterTdoa / tdoaEngine, peers-and-datasets.md §1.1):
//   baseline  |ddiff| < |A − B|: by the triangle inequality no position gives a larger difference;
//   geometry  |ddiff| / |A − B| < 0.85: beyond this the tag is near the extension of the baseline,
//             where the hyperbola's sensitivity |∇h| = 2·sin(θ/2) is small and errors blow up.
// Rejections are counted per reason.
#pragma once

#include <cstdint>
#include <string_view>

#include "rtls/core/anchor.hpp"
#include "rtls/core/measurement.hpp"

namespace rtls::ranging {

struct TdoaGateOptions {
  double baseline_margin = 0.0;  ///< m allowed beyond the baseline (noise); 0 = strict
  bool geometry_gate = true;
  double max_baseline_ratio = 0.85;  ///< Bitcraze's isGeometryGoodEnough threshold
};

enum class TdoaGateResult : uint8_t { kPass, kExceedsBaseline, kPoorGeometry, kInvalid };
std::string_view tdoa_gate_result_name(TdoaGateResult result);

struct TdoaGateStats {
  uint64_t passed = 0;
  uint64_t exceeds_baseline = 0;
  uint64_t poor_geometry = 0;
  uint64_t invalid = 0;  ///< anchor index out of range, A == B, or a non-finite difference
  uint64_t rejected() const { return exceeds_baseline + poor_geometry + invalid; }
};

class TdoaGate {
 public:
  explicit TdoaGate(const TdoaGateOptions& options = {}) : options_(options) {}
  /// Classifies and counts one difference.
  TdoaGateResult check(const AnchorSet& anchors, const TdoaMeas& m);
  const TdoaGateStats& stats() const { return stats_; }

 private:
  TdoaGateOptions options_;
  TdoaGateStats stats_;
};

}  // namespace rtls::ranging
