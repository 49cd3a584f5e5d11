// The tracking pipeline: epochs of any number of tags (engine/epoch_grouping.hpp) through one
// tracker per tag (track/tracker_manager.hpp) into Fix records — the same records `rtls solve`
// writes, with the filter as method and its flags — and explained skips.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/track/tracker.hpp"

namespace rtls::engine {

struct TrackSkip {
  double t = 0.0;
  std::string tag;
  track::TrackEvent event = track::TrackEvent::kWaitingForInit;
  const char* message = "";
};

struct TrackingStats {
  int tags = 0;
  track::TrackCounters totals;
  /// With anchor bias states: each tag's final bias estimate per anchor (m, anchor order).
  std::vector<std::pair<std::string, std::vector<double>>> anchor_biases;
  /// What each tag's filter learned of its noise, per kind it saw (honest_covariance.hpp,
  /// adaptive_noise.hpp).
  struct LearnedNoise {
    std::string kind;
    double scale = 1.0;       ///< σ factor
    double persistent = 0.0;  ///< ρ, the share of the row variance that persists epoch to epoch
  };
  std::vector<std::pair<std::string, std::vector<LearnedNoise>>> noise_scales;
  std::string summary() const;
};

/// The same, one epoch at a time (streaming): process() each epoch in order, then finish().
class TrackingRun {
 public:
  TrackingRun(const AnchorSet& anchors, const track::TrackerOptions& options,
              std::function<void(const Fix&)> on_fix, std::function<void(const TrackSkip&)> on_skip);
  ~TrackingRun();
  TrackingRun(const TrackingRun&) = delete;
  TrackingRun& operator=(const TrackingRun&) = delete;

  void process(const Epoch& epoch);
  /// Smooths and emits the held fixes (record_steps) and returns the totals.
  TrackingStats finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Tracks every epoch in order; fixes and skips go to the callbacks as they happen. With
/// options.record_steps the fixes are instead held back, smoothed per tag from the whole log (RTS,
/// track/rts_smoother.hpp, flag `smoothed`) and emitted at the end, in the order they were made.
TrackingStats track_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors,
                           const track::TrackerOptions& options,
                           const std::function<void(const Fix&)>& on_fix,
                           const std::function<void(const TrackSkip&)>& on_skip);

}  // namespace rtls::engine
