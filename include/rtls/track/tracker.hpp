// One tag's tracker: a KF that smooths one-shot fixes, or an EKF / UKF that consumes the raw ranges,
// TDOAs and AoAs of each epoch, with the motion model, gate, robust update and divergence monitor of
// this layer. Epochs go in, one Fix per epoch comes out (with covariance, method, anchors, residual
// and flags saying what the filter did), or an explained skip.
//
// Life cycle:
//   - initialisation from a one-shot solver on the first epoch it can solve (init_method; the KF
//     uses pre_method); until then epochs are skipped as kWaitingForInit;
//   - every epoch: predict over the actual dt, update, check P and the divergence window;
//   - an outage longer than max_gap, a covariance that is no longer positive definite or a detected
//     divergence re-initialise from the epoch's one-shot fix (flags reinitialised, diverged);
//   - an epoch older than the state (time went backwards) is skipped and counted; rows identical to
//     rows already used at the same time (duplicated records) are dropped and flagged.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/core/fix.hpp"
#include "rtls/core/measurement.hpp"
#include "rtls/models/robust_loss.hpp"
#include "rtls/solve/options.hpp"
#include "rtls/track/adaptive_noise.hpp"
#include "rtls/track/anchor_bias.hpp"
#include "rtls/track/divergence.hpp"
#include "rtls/track/gating.hpp"
#include "rtls/track/honest_covariance.hpp"
#include "rtls/track/motion_model.hpp"
#include "rtls/track/observation.hpp"
#include "rtls/track/row_judge.hpp"
#include "rtls/track/rts_smoother.hpp"
#include "rtls/track/supervisor.hpp"
#include "rtls/track/ukf.hpp"

namespace rtls::track {

enum class FilterKind : uint8_t { kKf, kEkf, kUkf };
enum class UpdateMode : uint8_t { kSequential, kBatch };

/// Tunables with their defaults (docs/tracking.md says where each value comes from).
/// A start from a one-shot fix is a hypothesis: its fixes are flagged unconfirmed until `epochs` epochs
/// have been filtered from it; if their mean e² (each capped, UpdateStats::nis_capped) is above
/// max_nis, the start is rejected and the track restarts from the epoch at hand.
struct ConfirmOptions {
  bool enabled = true;
  int epochs = 5;
  double max_nis = 4.0;
};

struct TrackerOptions {
  FilterKind filter = FilterKind::kEkf;
  MotionKind motion = MotionKind::kConstantVelocity;
  double accel_density = 0.3;  ///< CV: white-acceleration spectral density, m²/s³
  double jerk_density = 10.0;  ///< CA: white-jerk spectral density, m²/s⁵
  double z_factor = 1.0;       ///< 3D: density of the z axis as a factor of the horizontal one
  /// Noise defaults of the measurements, the 2D mode (fixed_height) and the one-shot solvers' options.
  SolveOptions solve;
  Method init_method = Method::kConsensus;      ///< one-shot solver that (re-)initialises EKF / UKF
  Method pre_method = Method::kGn;              ///< KF: the one-shot solver whose fixes it smooths
  UpdateMode update = UpdateMode::kSequential;  ///< EKF: scalar rows one by one, or all rows at once
  int iterations = 1;          ///< EKF batch: > 1 = iterated EKF (re-linearised at the updated state)
  Loss robust = Loss::kHuber;  ///< inflation R/w(e) of a row by its normalised innovation e
  double robust_k = 2.0;       ///< loss threshold in σ of the innovation
  UkfParams ukf;
  GateOptions gate;
  DivergenceOptions divergence;
  double max_gap = 1.0;             ///< s; a longer gap between epochs re-initialises
  bool reinit_on_gate_open = true;  ///< re-initialise from a one-shot fix when the gate opens
  bool init_inside_hull = true;     ///< every (re)start needs a fix inside the (grown) anchors' box
  double init_sigma_v = 1.0;        ///< m/s, initial velocity 1σ
  double init_sigma_a = 2.0;        ///< m/s², initial acceleration 1σ (CA)
  AnchorBiasOptions bias;           ///< EKF / UKF: per-anchor bias states (off by default)
  AdaptiveNoiseOptions adaptive;    ///< EKF / UKF: measurement noise learned per kind (on by default)
  HonestCovarianceOptions honest;   ///< EKF / UKF: reported covariance covers persistent errors (on)
  ConfirmOptions confirm;           ///< EKF / UKF: a (re)start is believed once the next epochs agree
  bool record_steps = false;        ///< keep one SmootherStep per fix for offline smoothing (allocates)
  /// s; > 0: the engine (engine/tracking.hpp) gives each fix out this late, smoothed over the steps
  /// recorded up to then (fixed_lag_smoother.hpp); record_steps then only feeds that window.
  double smooth_lag = 0.0;
  WeightHook weight_hook = nullptr;
  void* weight_context = nullptr;

  MotionModel motion_model() const;
};

Method filter_method(FilterKind f);

enum class TrackEvent : uint8_t { kFix, kWaitingForInit, kTimeBackwards, kDuplicate, kNoMeasurements };
const char* track_event_name(TrackEvent e);

struct TrackOutput {
  TrackEvent event = TrackEvent::kWaitingForInit;
  Fix fix;                   ///< valid when event == kFix
  const char* message = "";  ///< static explanation otherwise
};

struct TrackCounters {
  int epochs = 0;
  int fixes = 0;
  int waiting = 0;           ///< epochs skipped before the first initialisation succeeded
  int backwards = 0;         ///< epochs skipped because time went backwards
  int duplicate_epochs = 0;  ///< epochs whose every row was a duplicate
  int duplicate_rows = 0;
  int reinit_outage = 0;
  int reinit_divergence = 0;  ///< after a divergence or the gate opening
  int rows = 0, accepted = 0, gated = 0, impossible = 0, downweighted = 0;
  int coasted = 0;          ///< fixes without any accepted row (prediction only)
  int gate_open = 0;        ///< fixes made while the gate was open
  int unconfirmed = 0;      ///< fixes made before their (re)start was confirmed (flag unconfirmed)
  int rejected_starts = 0;  ///< (re)starts that the following epochs contradicted, and that were redone
};

class Tracker {
 public:
  Tracker(const TrackerOptions& options, const AnchorSet& anchors);
  TrackOutput process(const Epoch& epoch);
  const TrackState& state() const { return state_; }
  const TrackCounters& counters() const { return counters_; }
  const TrackerOptions& options() const { return options_; }
  /// The measurement noise learned so far (scale 1 for every kind when adaptive noise is off).
  const AdaptiveNoise& noise() const { return noise_; }
  const HonestCovariance& honesty() const { return honest_; }
  /// One step per fix emitted so far, when options.record_steps.
  const std::vector<SmootherStep>& steps() const { return steps_; }
  /// Appends the recorded steps to out and forgets them (fixed-lag smoothing keeps its own window).
  void move_steps(std::vector<SmootherStep>& out) {
    out.insert(out.end(), steps_.begin(), steps_.end());
    steps_.clear();
  }

 private:
  bool initialise(const Epoch& epoch, uint64_t& used, double& residual);
  /// Inside the anchors' box (grown; generously downwards): where a first fix may start.
  bool plausible_start(const Vec3& p) const;
  /// An epoch the track cannot take (time backwards, only duplicates, nothing usable): out says why.
  bool skip(const Epoch& epoch, bool same_time, uint32_t& flags, TrackOutput& out);
  /// First fix or restart after an outage; true when out is final for this epoch.
  bool start(const Epoch& epoch, bool same_time, Restart why, uint32_t flags, TrackOutput& out);
  /// Predict, update with the filter's strategy, supervise, emit the fix.
  TrackOutput update(const Epoch& epoch, bool same_time, uint32_t flags);
  void run_strategy(const Epoch& epoch, double dt, UpdateStats& st);
  /// A restart from the epoch's one-shot fix after the update lost the track.
  bool restart(const Epoch& epoch, Restart why, uint32_t flags, TrackOutput& out);
  TrackOutput fix_output(const Epoch& epoch, uint64_t used, double residual, int iterations, uint32_t flags);
  Fix make_fix(const Epoch& epoch, uint64_t used, double residual, int n_meas, int iterations,
               uint32_t flags) const;
  void drop_duplicates(bool same_time);
  /// The rows used now become the reference for duplicates at the same time stamp.
  void remember(bool same_time);
  void record_restart();
  bool learns_noise() const;
  /// The epoch's measurements with σ scaled by the learned noise (the one-shot start's weights).
  MeasurementArrays learned_sigmas(const Epoch& epoch) const;
  /// After an update on probation: true when the epochs since the (re)start contradict it.
  bool start_rejected(const UpdateStats& st, uint32_t& flags);

  TrackerOptions options_;
  const AnchorSet& anchors_;
  MotionModel motion_;
  TrackState state_;
  GateState gate_;
  DivergenceMonitor monitor_;
  AdaptiveNoise noise_;
  HonestCovariance honest_;
  int probation_ = 0;  // epochs until the current (re)start is judged; 0 = confirmed
  double probe_nis_ = 0.0;
  int probe_rows_ = 0;
  std::array<RowLinearisation, kMaxRows> at_posterior_;  // scratch: the epoch's rows at the posterior
  ObsList obs_, last_obs_;
  TrackCounters counters_;
  std::vector<SmootherStep> steps_;
};

}  // namespace rtls::track
