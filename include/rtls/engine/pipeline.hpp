// A per-tag pipeline: what happens to one tag's epochs in the live engine. A pipeline spec names the
// tags it applies to (exact ids, prefixes ending in '*', or "*") and how their epochs become fixes:
// a one-shot solver alone, or a tracker (KF on one-shot fixes, EKF / UKF on the raw measurements,
// track/tracker.hpp) with its motion model, gate and robust weighting. The first spec that matches a
// tag wins (config order), so a site can run an EKF for firefighters and one-shot fixes for assets.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/track/tracker.hpp"

namespace rtls::engine {

struct PipelineSpec {
  std::string name = "default";
  std::vector<std::string> tags{"*"};       ///< patterns: "*", "FF*", "T7"
  Method solver = Method::kGn;              ///< the one-shot solver (and the tracker's init method)
  std::optional<track::FilterKind> filter;  ///< none = one-shot fixes only
  track::TrackerOptions tracker;            ///< used when filter is set (its .solve is ignored: see solve)
  SolveOptions solve;                       ///< noise defaults, 2D mode, robust loss
  double max_residual = 0.0;                ///< m; > 0: a one-shot fix with a larger RMS residual is rejected
};

bool tag_matches(std::string_view pattern, std::string_view tag);
/// Index of the first spec whose patterns match the tag, or -1.
int match_pipeline(std::span<const PipelineSpec> specs, std::string_view tag);

enum class PipelineEvent : uint8_t { kFix, kSolveFailed, kRejected, kWaiting, kSkipped };
const char* pipeline_event_name(PipelineEvent e);

/// One tag's state: its tracker, if the spec has a filter.
class TagPipeline {
 public:
  TagPipeline(const PipelineSpec& spec, const AnchorSet& anchors);
  /// Turns one epoch into `fix` (kFix) or says why not (message is static or kept in this object).
  PipelineEvent process(const Epoch& epoch, Fix& fix, const char*& message);
  const PipelineSpec& spec() const { return spec_; }

 private:
  const PipelineSpec& spec_;
  const AnchorSet& anchors_;
  std::optional<track::Tracker> tracker_;
};

}  // namespace rtls::engine
