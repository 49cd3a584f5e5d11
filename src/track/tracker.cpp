#include "rtls/track/tracker.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "rtls/models/kinds.hpp"
#include "rtls/solve/solvers.hpp"
#include "rtls/track/kalman_update.hpp"
#include "rtls/track/row_update.hpp"
#include "rtls/track/update_strategies.hpp"

namespace rtls::track {
namespace {

bool same_row(const ScalarObs& a, const ScalarObs& b) {
  return a.z == b.z && a.row == b.row && a.source.index() == b.source.index() && a.anchors == b.anchors;
}

}  // namespace

MotionModel TrackerOptions::motion_model() const {
  MotionModel m;
  m.kind = motion;
  m.dims = solve.fixed_height ? 2 : 3;
  m.spectral_density = motion == MotionKind::kConstantVelocity ? accel_density : jerk_density;
  m.z_factor = z_factor;
  return m;
}

Method filter_method(FilterKind f) {
  switch (f) {
    case FilterKind::kKf:
      return Method::kKf;
    case FilterKind::kEkf:
      return Method::kEkf;
    case FilterKind::kUkf:
      return Method::kUkf;
  }
  return Method::kEkf;
}

const char* track_event_name(TrackEvent e) {
  switch (e) {
    case TrackEvent::kFix:
      return "fix";
    case TrackEvent::kWaitingForInit:
      return "waiting_for_init";
    case TrackEvent::kTimeBackwards:
      return "time_backwards";
    case TrackEvent::kDuplicate:
      return "duplicate";
    case TrackEvent::kNoMeasurements:
      return "no_measurements";
  }
  return "unknown";
}

Tracker::Tracker(const TrackerOptions& options, const AnchorSet& anchors)
    : options_(options), anchors_(anchors), motion_(options.motion_model()) {
  gate_ = initial_gate(options_.gate);
}

bool Tracker::plausible_start(const Vec3& p) const {
  if (anchors_.empty()) return true;
  Vec3 lo = anchors_.position(0), hi = lo;
  for (int i = 1; i < anchors_.size(); ++i) {
    lo = lo.cwiseMin(anchors_.position(i));
    hi = hi.cwiseMax(anchors_.position(i));
  }
  // The anchors' box grown by 10 % of its size (at least 0.5 m); downwards by its horizontal size,
  // because tags below a planar ceiling layout are normal and tags above the highest anchor are not.
  const double margin = std::max(0.1 * (hi - lo).norm(), 0.5);
  const double below = std::max((hi - lo).head<2>().norm(), margin);
  return p.x() >= lo.x() - margin && p.x() <= hi.x() + margin && p.y() >= lo.y() - margin &&
         p.y() <= hi.y() + margin && p.z() >= lo.z() - below && p.z() <= hi.z() + margin;
}

MeasurementArrays Tracker::learned_sigmas(const Epoch& epoch) const {
  MeasurementArrays m(epoch.view());
  if (!learns_noise()) return m;
  int kind = 0;
  for_each_kind(m, [&](auto& list) {
    for (size_t i = 0; i < list.n; ++i) {
      auto& x = list.items[i];
      using K = std::remove_cvref_t<decltype(x)>;
      const double s = x.sigma > 0.0 ? x.sigma : models::Model<K>::default_sigma(options_.solve.noise);
      x.sigma = s * noise_.scale(kind);
    }
    ++kind;
  });
  return m;
}

bool Tracker::initialise(const Epoch& epoch, uint64_t& used, double& residual) {
  const bool kf = options_.filter == FilterKind::kKf;
  const Method m = kf ? options_.pre_method : options_.init_method;
  // The start weighs the measurements as the filter has learned to (a restart of a UTIL flight sees
  // TDOAs 3–4 times noisier than configured, and the consensus' 3σ bound must know it).
  const MeasurementArrays weighed = learned_sigmas(epoch);
  const MeasurementView view = weighed.view();
  auto usable = [](const SolveResult& x) { return x.ok() && x.p.allFinite() && x.cov.allFinite(); };
  const bool running = state_.initialised && state_.x.allFinite();
  // Re-initialising a running track: a solve started at (and ranking roots by) the track's position
  // avoids the mirror solutions a cold start can pick with few anchors.
  SolveOptions local = options_.solve;
  if (running) {
    local.initial = state_.position();
    local.prior = state_.position();
  }
  // The consensus tries the track's position as a start beside the closed form and scores both; any
  // other method solves twice, and the cold solution wins only if it explains the epoch clearly better.
  SolveResult r = solve(m, anchors_, view, running && m == Method::kConsensus ? local : options_.solve);
  if (running && m != Method::kConsensus) {
    const SolveResult rl = solve(m, anchors_, view, local);
    if (usable(rl) && (!usable(r) || rl.residual_rms <= 1.5 * r.residual_rms)) r = rl;
  }
  if (!usable(r)) return false;
  // A cold start outside the site is usually a mirror root or garbage data (UTIL: the tag on the
  // floor, level with the low anchors, gives z ≈ 9 m); wait for a better epoch.
  // The same holds for a restart: a lost UTIL track on the floor restarted 11 m up, on the mirror root
  // that the TDOAs of a tag level with the low anchors allow.
  if (options_.init_inside_hull && !plausible_start(r.p)) return false;
  const TrackState previous = state_;
  state_ = initial_state(motion_, epoch.t, r.p, r.cov, options_.init_sigma_v, options_.init_sigma_a);
  if (options_.solve.fixed_height) state_.fixed_z = *options_.solve.fixed_height;
  if (options_.bias.enabled() && options_.filter != FilterKind::kKf)
    add_bias_states(state_, anchors_.size(), options_.bias, &previous);
  gate_ = initial_gate(options_.gate);
  monitor_.reset();
  probation_ = options_.confirm.enabled && !kf ? std::max(1, options_.confirm.epochs) : 0;
  probe_nis_ = 0.0;
  probe_rows_ = 0;
  // A first start is judged too, by the configured σ while nothing is learned: where that σ is far too
  // small (UTIL's TDOAs, 3–4×) good starts are redone until the learned σ catches up (16 times on
  // UTIL traj14 before take-off, one one-shot fix each, every fix flagged), while a mirror root of a
  // tag on the floor is not kept for seconds.
  used = r.used;
  residual = r.residual_rms;
  return true;
}

bool Tracker::learns_noise() const { return options_.adaptive.enabled && options_.filter != FilterKind::kKf; }

void Tracker::record_restart() {
  if (options_.record_steps) steps_.push_back({0.0, state_.x, state_.x, state_.P, state_.P, true});
}

void Tracker::drop_duplicates(bool same_time) {
  int out = 0;
  for (int i = 0; i < obs_.n; ++i) {
    const ScalarObs& o = obs_.rows[static_cast<size_t>(i)];
    bool dup = false;
    for (int j = 0; j < out && !dup; ++j) dup = same_row(o, obs_.rows[static_cast<size_t>(j)]);
    for (int j = 0; same_time && j < last_obs_.n && !dup; ++j)
      dup = same_row(o, last_obs_.rows[static_cast<size_t>(j)]);
    if (dup) {
      ++counters_.duplicate_rows;
      continue;
    }
    if (out != i) obs_.rows[static_cast<size_t>(out)] = o;
    ++out;
  }
  obs_.n = out;
}

Fix Tracker::make_fix(const Epoch& epoch, uint64_t used, double residual, int n_meas, int iterations,
                      uint32_t flags) const {
  Fix f;
  f.t = epoch.t;
  f.tag = epoch.tag;
  f.p = state_.position();
  f.cov = state_.position_cov();
  f.method = filter_method(options_.filter);
  f.n_meas = n_meas;
  f.residual = residual;
  f.iterations = iterations;
  f.flags = flags;
  if (state_.dims == 2) f.flags |= fix_flag::kFixedHeight;
  // Anchors in the epoch's measurement order, each once (one allocation for the list).
  f.anchors.reserve(static_cast<size_t>(anchors_.size()));
  models::for_each_anchor(
      epoch,
      [&](int a) {
        const std::string& id = anchors_[a].id;
        if (std::find(f.anchors.begin(), f.anchors.end(), id) == f.anchors.end()) f.anchors.push_back(id);
      },
      used);
  return f;
}

void Tracker::remember(bool same_time) {
  if (same_time) {
    for (int i = 0; i < obs_.n && last_obs_.n < kMaxRows; ++i)
      last_obs_.rows[static_cast<size_t>(last_obs_.n++)] = obs_.rows[static_cast<size_t>(i)];
  } else {
    // Only the rows in use: the list has room for kMaxRows, and copying all of it cost more than a
    // sequential EKF update (callgrind, docs/performance.md).
    last_obs_.n = obs_.n;
    last_obs_.impossible = obs_.impossible;
    last_obs_.zero_weight = obs_.zero_weight;
    std::copy_n(obs_.rows.begin(), obs_.n, last_obs_.rows.begin());
  }
}

bool Tracker::start_rejected(const UpdateStats& st, uint32_t& flags) {
  if (probation_ == 0) return false;
  probe_nis_ += st.nis_capped;
  probe_rows_ += st.rows;
  if (--probation_ > 0) {
    flags |= fix_flag::kUnconfirmed;
    return false;
  }
  if (probe_rows_ == 0 || probe_nis_ / probe_rows_ <= options_.confirm.max_nis) return false;
  ++counters_.rejected_starts;
  return true;
}

TrackOutput Tracker::fix_output(const Epoch& epoch, uint64_t used, double residual, int iterations,
                                uint32_t flags) {
  ++counters_.fixes;
  if (probation_ > 0) flags |= fix_flag::kUnconfirmed;
  if (flags & fix_flag::kUnconfirmed) ++counters_.unconfirmed;
  TrackOutput out;
  out.event = TrackEvent::kFix;
  out.fix = make_fix(epoch, used, residual, std::popcount(used), iterations, flags);
  return out;
}

bool Tracker::skip(const Epoch& epoch, bool same_time, uint32_t& flags, TrackOutput& out) {
  if (state_.initialised && epoch.t < state_.t - 1e-9) {
    ++counters_.backwards;
    out.event = TrackEvent::kTimeBackwards;
    out.message = "time went backwards: epoch older than the track, skipped";
    return true;
  }
  const int before = obs_.n;
  drop_duplicates(same_time);
  if (obs_.n < before) flags |= fix_flag::kDuplicate;
  if (before > 0 && obs_.n == 0) {
    ++counters_.duplicate_epochs;
    out.event = TrackEvent::kDuplicate;
    out.message = "every measurement repeats one already used at this time, skipped";
    return true;
  }
  if (obs_.n == 0 && options_.filter != FilterKind::kKf) {
    out.event = TrackEvent::kNoMeasurements;
    out.message = "no usable measurement (physically impossible, zero weight or invalid)";
    return true;
  }
  return false;
}

bool Tracker::start(const Epoch& epoch, bool same_time, Restart why, uint32_t flags, TrackOutput& out) {
  uint64_t used = 0;
  double residual = kNaN;
  if (initialise(epoch, used, residual)) {
    if (why == Restart::kOutage) {
      ++counters_.reinit_outage;
      flags |= fix_flag::kReinitialised;
    }
    remember(same_time);
    record_restart();
    out = fix_output(epoch, used, residual, 0, flags);
    return true;
  }
  if (why != Restart::kOutage) {
    ++counters_.waiting;
    out.event = TrackEvent::kWaitingForInit;
    out.message = "waiting for a one-shot fix to initialise from";
    return true;
  }
  // Lost after an outage and no fix to restart from: coast (P grows with the gap) and let the open gate
  // take the next measurements.
  state_.initialised = true;
  return false;
}

void Tracker::run_strategy(const Epoch& epoch, double dt, UpdateStats& st) {
  const RowJudge judge(gate_, options_.gate, options_.robust, options_.robust_k,
                       options_.divergence.nis_clamp);
  switch (options_.filter) {
    case FilterKind::kKf:
      update_kf(state_, epoch, anchors_, options_.pre_method, options_.solve, dt, judge, st);
      break;
    case FilterKind::kEkf:
      if (options_.update == UpdateMode::kBatch)
        update_ekf_batch(state_, obs_, anchors_, options_.iterations, dt, judge, st);
      else
        update_ekf_sequential(state_, obs_, anchors_, dt, judge, st);
      break;
    case FilterKind::kUkf:
      update_ukf(state_, obs_, anchors_, options_.ukf, dt, judge, st);
      break;
  }
}

bool Tracker::restart(const Epoch& epoch, Restart why, uint32_t flags, TrackOutput& out) {
  uint64_t used = 0;
  double residual = kNaN;
  if (!initialise(epoch, used, residual)) return false;
  record_restart();
  if (why != Restart::kRejected) ++counters_.reinit_divergence;
  flags |= fix_flag::kReinitialised;
  if (why == Restart::kGateOpened) flags |= fix_flag::kGateOpen;
  if (why == Restart::kDiverged) flags |= fix_flag::kDiverged;
  out = fix_output(epoch, used, residual, 0, flags);
  return true;
}

TrackOutput Tracker::update(const Epoch& epoch, bool same_time, uint32_t flags) {
  const double dt = std::max(0.0, epoch.t - state_.t);
  const bool was_open = gate_.open;
  predict(state_, motion_, dt);
  state_.t = std::max(state_.t, epoch.t);
  SmootherStep step;
  if (options_.record_steps) step = {dt, state_.x, {}, state_.P, {}, false};
  UpdateStats st;
  run_strategy(epoch, dt, st);
  remember(same_time);
  monitor_.push(st.rows, st.outliers, st.nis);
  counters_.rows += st.rows;
  counters_.accepted += st.accepted;
  counters_.gated += st.gated;
  counters_.downweighted += st.downweighted;
  const Restart why = start_rejected(st, flags)
                          ? Restart::kRejected
                          : after_update(gate_.open && !was_open, options_.reinit_on_gate_open, state_,
                                         monitor_, options_.divergence);
  if (why != Restart::kNone) {
    TrackOutput out;
    if (restart(epoch, why, flags, out)) return out;
    if (why == Restart::kDiverged) flags |= fix_flag::kDiverged;
    if (why == Restart::kRejected) {
      // No one-shot fix to restart from: the track stays on probation until an epoch gives one.
      flags |= fix_flag::kUnconfirmed;
      probation_ = 1;
    }
  }
  // Residuals of a lost or re-acquiring filter say more about the state than about the noise.
  const bool learn_noise = learns_noise() && why == Restart::kNone && !gate_.open && !was_open;
  const bool learn_honest =
      options_.honest.enabled && options_.filter != FilterKind::kKf && why == Restart::kNone;
  if (learn_noise || learn_honest) {
    for (int i = 0; i < obs_.n; ++i)
      at_posterior_[static_cast<size_t>(i)] =
          linearise_row(obs_.rows[static_cast<size_t>(i)], anchors_, state_, state_.x);
    const std::span<const RowLinearisation> at(at_posterior_.data(), static_cast<size_t>(obs_.n));
    if (learn_noise) noise_.learn(options_.adaptive, obs_, at, state_);
    if (learn_honest) honest_.learn(options_.honest, obs_, at, state_, epoch.t, st.rows, st.nis_capped);
  }
  if (st.gated > 0) flags |= fix_flag::kGated;
  if (st.downweighted > 0) flags |= fix_flag::kOutliers;
  if (st.accepted == 0) {
    flags |= fix_flag::kCoasted;
    ++counters_.coasted;
  }
  if (gate_.open) {
    flags |= fix_flag::kGateOpen;
    ++counters_.gate_open;
  }
  if (options_.record_steps) {
    step.x_upd = state_.x;
    step.p_upd = state_.P;
    steps_.push_back(step);
  }
  const double residual = st.accepted > 0 ? std::sqrt(st.residual_sq / std::max(1, st.accepted)) : kNaN;
  TrackOutput out = fix_output(epoch, st.used, residual, st.iterations, flags);
  if (options_.filter != FilterKind::kKf) {
    bool high = false;
    out.fix.cov = honest_.report(options_.honest, state_, high);
    if (high || (learns_noise() && noise_.saturated(options_.adaptive)))
      out.fix.flags |= fix_flag::kHighResidual;
  }
  return out;
}

TrackOutput Tracker::process(const Epoch& epoch) {
  ++counters_.epochs;
  collect_observations(epoch, anchors_, options_.solve.noise, obs_, options_.weight_hook,
                       options_.weight_context);
  counters_.impossible += obs_.impossible;
  if (learns_noise()) noise_.apply(obs_);
  TrackOutput out;
  uint32_t flags = 0;
  const bool same_time = state_.initialised && epoch.t <= state_.t + 1e-9;
  if (skip(epoch, same_time, flags, out)) return out;
  const Restart why = state_.initialised ? before_update(state_, epoch.t, options_.max_gap) : Restart::kNone;
  if ((!state_.initialised || why == Restart::kOutage) && start(epoch, same_time, why, flags, out))
    return out;
  return update(epoch, same_time, flags);
}

}  // namespace rtls::track
