// A per-tag pipeline: what happens to one tag's epochs in the live engine. A pipeline spec names the
// tags it applies to (exact ids, prefixes ending in '*', or "*") and how their epochs become fixes:
// a one-shot solver alone, or a tracker (KF on one-shot fixes, EKF / UKF on the raw measurements,
// track/tracker.hpp) with its motion model, gate and robust weighting. The first spec that matches a
// tag wins (config order), so a site can run an EKF for firefighters and one-shot fixes for assets.
// A spec may name an NLOS model: every epoch then passes the channel stage (engine/channel_stage.hpp)
// before it is solved, and each fix carries what the stage did (Fix::channel, the kNlos flag).
// A tracker with tracker.smooth_lag > 0 gives each fix out that many seconds late, smoothed over the
// fixes made since (engine/lag_window.hpp): process() then reports kDelayed while the window fills,
// and an epoch can release several fixes (take the rest with next_ready()).
#pragma once

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/engine/channel_stage.hpp"
#include "rtls/engine/lag_window.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/track/tracker.hpp"

namespace rtls::engine {

/// NLOS identification of a pipeline: none without a model.
struct PipelineNlos {
  std::shared_ptr<const nlos::Classifier> model;
  std::shared_ptr<const nlos::RangeErrorModel> bias;  ///< for Mitigation::kCorrect
  nlos::MitigationOptions mitigation;
  std::string model_path;  ///< where the model comes from (reports, the health API)
  std::string bias_path;   ///< where the range-error model comes from
};

struct PipelineSpec {
  std::string name = "default";
  std::vector<std::string> tags{"*"};       ///< patterns: "*", "FF*", "T7"
  Method solver = Method::kGn;              ///< the one-shot solver (and the tracker's init method)
  std::optional<track::FilterKind> filter;  ///< none = one-shot fixes only
  track::TrackerOptions tracker;            ///< used when filter is set (its .solve is ignored: see solve)
  SolveOptions solve;                       ///< noise defaults, 2D mode, robust loss
  double max_residual = 0.0;                ///< m; > 0: a one-shot fix with a larger RMS residual is rejected
  PipelineNlos nlos;
};

bool tag_matches(std::string_view pattern, std::string_view tag);
/// Index of the first spec whose patterns match the tag, or -1.
int match_pipeline(std::span<const PipelineSpec> specs, std::string_view tag);

enum class PipelineEvent : uint8_t {
  kFix,
  kSolveFailed,
  kRejected,
  kWaiting,
  kSkipped,
  kDelayed,  ///< fixed-lag smoothing: the epoch's fix is held until its lag has passed
};
const char* pipeline_event_name(PipelineEvent e);

/// One tag's state: its tracker, if the spec has a filter.
class TagPipeline {
 public:
  TagPipeline(const PipelineSpec& spec, const AnchorSet& anchors);
  /// Turns one epoch into `fix` (kFix) or says why not (message is static or kept in this object).
  /// With a smoothing lag, `fix` is the oldest fix the epoch released; next_ready() gives the others.
  PipelineEvent process(const Epoch& epoch, Fix& fix, const char*& message);
  /// Further fixes released by the last process() or flush(), oldest first; false when none is left.
  bool next_ready(Fix& fix);
  /// Releases every fix the smoothing window holds (next_ready() then gives them); false if none.
  bool flush();
  /// s; 0 when the pipeline gives fixes out at once.
  double lag() const { return lag_ ? spec_.tracker.smooth_lag : 0.0; }
  const PipelineSpec& spec() const { return spec_; }
  /// The channel stage, if the spec has an NLOS model; its last_* describe the last processed epoch.
  const ChannelStage* channel() const { return channel_ ? &*channel_ : nullptr; }

 private:
  PipelineEvent solve_epoch(const Epoch& epoch, Fix& fix, const char*& message);

  const PipelineSpec& spec_;
  const AnchorSet& anchors_;
  std::optional<track::Tracker> tracker_;
  std::optional<ChannelStage> channel_;
  std::optional<LagWindow> lag_;
  std::vector<Fix> ready_;  // released by the lag window, not yet taken
  size_t next_ = 0;
  Epoch work_;  // the mitigated copy of the epoch (its vectors keep their capacity)
};

}  // namespace rtls::engine
