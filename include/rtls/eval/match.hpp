// Time matching of estimates to truth. Truth is sampled at its own rate (Vicon ≈ 200 Hz), estimates
// at theirs, so truth is linearly interpolated at each estimate time. An estimate is not scored
// (and is counted) when it lies outside the truth time span, when the two truth samples around it
// are more than max_gap apart (a tracking drop-out: interpolating across it would invent truth), or
// when no truth exists for its tag.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "rtls/core/types.hpp"
#include "rtls/eval/track.hpp"

namespace rtls::eval {

struct MatchOptions {
  double time_offset = 0.0;  ///< s, added to every estimate time first (clock offset between systems)
  double max_gap = 0.5;      ///< s; +inf disables the gap check
};

struct MatchedPoint {
  double t = 0.0;  ///< estimate time + time_offset, the time truth was evaluated at
  std::string tag;
  Vec3 estimate = nan_vec3();
  Vec3 truth = nan_vec3();
  Mat3 cov = Mat3::Constant(kNaN);  ///< the estimate's covariance (NaN when it states none)
  uint32_t flags = 0;               ///< the estimate's flags
};

/// Why estimates were not scored.
struct MatchCounts {
  int matched = 0;
  int outside_span = 0;  ///< before the first or after the last truth sample of the track
  int gap = 0;           ///< neighbouring truth samples more than max_gap apart
  int no_truth = 0;      ///< truth is tagged and has no track for the estimate's tag
  int non_finite = 0;    ///< non-finite estimate t, x or y (or z when 3-D scoring is forced)
  int skipped() const { return outside_span + gap + no_truth + non_finite; }
};

struct MatchResult {
  std::vector<MatchedPoint> points;  ///< in estimate order
  MatchCounts counts;
};

/// Truth is "tagged" if any truth point has a non-empty tag: then each estimate is matched against
/// the truth track of its own tag. Otherwise the single truth track serves every estimate. Truth
/// need not be sorted (it is sorted per tag here).
MatchResult match_to_truth(std::span<const TrackPoint> estimates, std::span<const TrackPoint> truth,
                           const MatchOptions& options = {});

enum class InterpStatus : uint8_t { kOk, kOutsideSpan, kGap };
struct Interpolated {
  InterpStatus status = InterpStatus::kOutsideSpan;
  Vec3 p = nan_vec3();
};
/// Truth of one track, sorted by t, linearly interpolated at t. A t equal to a sample's time takes
/// that sample whatever the gaps around it.
Interpolated interpolate(std::span<const TrackPoint> sorted, double t, double max_gap);

}  // namespace rtls::eval
