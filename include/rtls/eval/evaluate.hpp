// Scoring estimates against truth: match in time (match.hpp), then error statistics (stats.hpp),
// pooled over all tags and per estimate tag. io/eval_json.hpp turns the report into JSON.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>

#include "rtls/eval/consistency.hpp"
#include "rtls/eval/match.hpp"
#include "rtls/eval/stats.hpp"
#include "rtls/eval/track.hpp"

namespace rtls::eval {

enum class Dims : uint8_t {
  kAuto,  ///< 2-D if any matched estimate or truth point has a non-finite z, else 3-D
  k2d,    ///< horizontal only: dz is set to 0, so every "3d" figure is horizontal
  k3d,    ///< points without a finite z are not scored (counted as non_finite)
};

struct EvalOptions {
  MatchOptions match;
  Dims dims = Dims::kAuto;
};

struct EvalReport {
  ErrorStats pooled;
  std::map<std::string, ErrorStats> tags;  ///< per estimate tag (untagged estimates under "")
  MatchCounts counts;
  ConsistencyStats consistency;  ///< pooled over all tags
  int dims = 3;                  ///< 2 or 3, as scored
};

EvalReport evaluate(std::span<const TrackPoint> estimates, std::span<const TrackPoint> truth,
                    const EvalOptions& options = {});

/// Scores matched points (dims 2: dz = 0). counts.matched = points.size(), other counts 0.
EvalReport score(std::span<const MatchedPoint> points, int dims);

/// 2 if any point has a non-finite estimate or truth z, else 3.
int auto_dims(std::span<const MatchedPoint> points);

}  // namespace rtls::eval
