#include "rtls/track/tracker.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <bit>
#include <cmath>

#include "rtls/models/kinds.hpp"
#include "rtls/solve/solvers.hpp"
#include "rtls/track/kalman_update.hpp"

namespace rtls::track {
namespace {

bool same_row(const ScalarObs& a, const ScalarObs& b) {
  return a.source.index() == b.source.index() && a.row == b.row && a.anchors == b.anchors && a.z == b.z;
}

// Scalar-equivalent normalised innovation of a d-dimensional NIS: the ±e σ scalar gate with the
// same tail probability, so that one gate threshold serves rows and position fixes.
double equivalent_e(double nis, int dof) {
  if (dof == 1) return std::sqrt(std::max(nis, 0.0));
  const double p = chi2_cdf(dof, nis);
  if (p >= 1.0 - 1e-15) return 8.0;  // beyond double resolution of the tail: far outside any gate
  return std::sqrt(chi2_quantile(1, p));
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

bool Tracker::initialise(const Epoch& epoch, uint64_t& used, double& residual) {
  const Method m = options_.filter == FilterKind::kKf ? options_.pre_method : options_.init_method;
  SolveResult r = solve(m, anchors_, epoch.view(), options_.solve);
  auto usable = [](const SolveResult& x) { return x.ok() && x.p.allFinite() && x.cov.allFinite(); };
  if (state_.initialised && state_.x.allFinite()) {
    // Re-initialising a running track: a solve started at (and ranking roots by) the track's
    // position avoids the mirror solutions a cold start can pick with few anchors. The cold
    // solution wins only if it explains the epoch clearly better.
    SolveOptions local = options_.solve;
    local.initial = state_.position();
    local.prior = state_.position();
    const SolveResult rl = solve(m, anchors_, epoch.view(), local);
    if (usable(rl) && (!usable(r) || rl.residual_rms <= 1.5 * r.residual_rms)) r = rl;
  }
  if (!usable(r)) return false;
  // A cold start outside the site is usually a mirror root or garbage data (UTIL: the tag on the
  // floor, level with the low anchors, gives z ≈ 9 m); wait for a better epoch.
  if (!state_.initialised && options_.init_inside_hull && !plausible_start(r.p)) return false;
  const TrackState previous = state_;
  state_ = initial_state(motion_, epoch.t, r.p, r.cov, options_.init_sigma_v, options_.init_sigma_a);
  if (options_.solve.fixed_height) state_.fixed_z = *options_.solve.fixed_height;
  if (options_.bias.enabled() && options_.filter != FilterKind::kKf)
    add_bias_states(state_, anchors_.size(), options_.bias, &previous);
  gate_ = initial_gate(options_.gate);
  monitor_.reset();
  used = r.used;
  residual = r.residual_rms;
  return true;
}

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
    obs_.rows[static_cast<size_t>(out++)] = o;
  }
  obs_.n = out;
}

bool Tracker::judge(double e, double dt_row, double& weight, UpdateStats& st) {
  ++st.rows;
  st.nis += std::min(e * e, options_.divergence.nis_clamp);
  if (std::abs(e) > options_.gate.threshold) ++st.outliers;
  if (!gate_row(gate_, options_.gate, e, dt_row)) {
    ++st.gated;
    return false;
  }
  // While the gate is open the filter must be able to move: never redescend to 0 then.
  const RobustLoss loss =
      gate_.open && options_.robust == RobustLoss::kTukey ? RobustLoss::kHuber : options_.robust;
  weight = robust_weight(loss, e, options_.robust_k);
  if (!(weight > 0.0)) {
    ++st.gated;
    return false;
  }
  if (weight < 1.0) ++st.downweighted;
  return true;
}

void Tracker::update_ekf_sequential(double dt, UpdateStats& st) {
  const int n = state_.size(), d = state_.dims;
  const double dt_row = obs_.n > 0 ? dt / obs_.n : 0.0;
  StateRow h(n);
  for (int i = 0; i < obs_.n; ++i) {
    const ScalarObs& o = obs_.rows[static_cast<size_t>(i)];
    const auto pr = predict_obs(o, anchors_, state_.position());
    if (!pr.valid) continue;
    h.setZero();
    h.head(d) = pr.jacobian.head(d);
    add_bias_jacobian(o, state_, h);
    const double nu = innovation(o, pr.value + bias_of(o, state_, state_.x));
    const double r = o.sigma * o.sigma;
    const double e = nu / std::sqrt(innovation_variance(state_, h, r));
    double w = 1.0;
    if (!judge(e, dt_row, w, st)) continue;
    scalar_update(state_, h, nu, r / w);
    ++st.accepted;
    st.residual_sq += nu * nu;
    st.used |= uint64_t{1} << o.meas;
  }
  st.iterations = 1;
}

void Tracker::update_ekf_batch(double dt, UpdateStats& st) {
  const int n = state_.size(), d = state_.dims, m = obs_.n;
  const double dt_row = m > 0 ? dt / m : 0.0;
  const TrackState prior = state_;
  bool use[kMaxRows];
  RowsVec r_eff(m);
  int used_rows = 0;
  // Gate and weights from the innovations at the prior.
  for (int i = 0; i < m; ++i) {
    const ScalarObs& o = obs_.rows[static_cast<size_t>(i)];
    const auto pr = predict_obs(o, anchors_, prior.position());
    use[i] = false;
    if (!pr.valid) continue;
    StateRow h = StateRow::Zero(n);
    h.head(d) = pr.jacobian.head(d);
    add_bias_jacobian(o, prior, h);
    const double nu = innovation(o, pr.value + bias_of(o, prior, prior.x));
    const double r = o.sigma * o.sigma;
    double w = 1.0;
    if (!judge(nu / std::sqrt(innovation_variance(prior, h, r)), dt_row, w, st)) continue;
    use[i] = true;
    r_eff(i) = r / w;
    ++used_rows;
    st.residual_sq += nu * nu;
    st.used |= uint64_t{1} << o.meas;
  }
  if (used_rows == 0) return;
  // Iterated EKF: x_{j+1} = x⁻ + K_j (z − h(x_j) − H_j (x⁻ − x_j)), P from the last linearisation.
  StateVec xj = prior.x;
  const int iters = std::max(1, options_.iterations);
  for (int it = 0; it < iters; ++it) {
    ObsMat h = ObsMat::Zero(used_rows, n);
    RowsVec nu(used_rows), rr(used_rows);
    TrackState lin = prior;
    lin.x = xj;
    const Vec3 pj = lin.position();
    int k = 0;
    for (int i = 0; i < m; ++i) {
      if (!use[i]) continue;
      const ScalarObs& o = obs_.rows[static_cast<size_t>(i)];
      const auto pr = predict_obs(o, anchors_, pj);
      StateRow hk = StateRow::Zero(n);
      hk.head(d) = pr.jacobian.head(d);
      add_bias_jacobian(o, prior, hk);
      h.row(k) = hk;
      nu(k) = innovation(o, pr.value + bias_of(o, prior, xj)) - (hk * (prior.x - xj))(0, 0);
      rr(k) = r_eff(i);
      ++k;
    }
    TrackState next = prior;
    if (!batch_update(next, h, nu, rr)) return;
    const double step = (next.x - xj).head(d).norm();
    xj = next.x;
    state_ = next;
    st.iterations = it + 1;
    if (step < 1e-4) break;
  }
  st.accepted = used_rows;
}

void Tracker::update_ukf(double dt, UpdateStats& st) {
  const int m = obs_.n;
  const double dt_row = m > 0 ? dt / m : 0.0;
  UnscentedPrediction up;
  unscented_predict(state_, options_.ukf, anchors_, obs_.rows.data(), m, up);
  if (!up.ok) return;
  bool use[kMaxRows];
  RowsVec r_eff(m);
  int used_rows = 0;
  for (int i = 0; i < m; ++i) {
    const ScalarObs& o = obs_.rows[static_cast<size_t>(i)];
    const double r = o.sigma * o.sigma;
    double w = 1.0;
    use[i] = judge(up.nu(i) / std::sqrt(up.s_h(i, i) + r), dt_row, w, st);
    if (!use[i]) continue;
    r_eff(i) = r / w;
    ++used_rows;
    st.residual_sq += up.nu(i) * up.nu(i);
    st.used |= uint64_t{1} << o.meas;
  }
  if (used_rows == 0 || !unscented_update(state_, up, r_eff, use)) {
    st.accepted = 0;
    st.used = 0;
    return;
  }
  st.accepted = used_rows;
  st.iterations = 1;
}

void Tracker::update_kf(const Epoch& epoch, double dt, UpdateStats& st) {
  const SolveResult r = solve(options_.pre_method, anchors_, epoch.view(), options_.solve);
  const int d = state_.dims;
  if (!r.ok() || !r.p.allFinite() || !r.cov.allFinite()) return;
  Mat3 R = r.cov;
  for (int i = 0; i < d; ++i) R(i, i) = std::max(R(i, i), 1e-8);
  Vec3 nu = Vec3::Zero();
  nu.head(d) = r.p.head(d) - state_.x.head(d);
  Mat3 S = Mat3::Identity();
  S.topLeftCorner(d, d) = state_.P.topLeftCorner(d, d) + R.topLeftCorner(d, d);
  const double nis = nu.dot(S.ldlt().solve(nu));
  double w = 1.0;
  if (!judge(equivalent_e(nis, d), dt, w, st)) return;
  if (!position_update(state_, r.p, R / w)) return;
  st.accepted = 1;
  st.residual_sq = nu.squaredNorm();
  st.used = r.used;
  st.iterations = r.iterations;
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

TrackOutput Tracker::process(const Epoch& epoch) {
  ++counters_.epochs;
  TrackOutput out;
  uint32_t flags = 0;
  collect_observations(epoch, anchors_, options_.solve.noise, obs_, options_.weight_hook,
                       options_.weight_context);
  counters_.impossible += obs_.impossible;
  if (state_.initialised && epoch.t < state_.t - 1e-9) {
    ++counters_.backwards;
    out.event = TrackEvent::kTimeBackwards;
    out.message = "time went backwards: epoch older than the track, skipped";
    return out;
  }
  const bool same_time = state_.initialised && epoch.t <= state_.t + 1e-9;
  const int before = obs_.n;
  drop_duplicates(same_time);
  if (obs_.n < before) flags |= fix_flag::kDuplicate;
  if (before > 0 && obs_.n == 0) {
    ++counters_.duplicate_epochs;
    out.event = TrackEvent::kDuplicate;
    out.message = "every measurement repeats one already used at this time, skipped";
    return out;
  }
  if (obs_.n == 0 && options_.filter != FilterKind::kKf) {
    out.event = TrackEvent::kNoMeasurements;
    out.message = "no usable measurement (physically impossible, zero weight or invalid)";
    return out;
  }
  // Rows used now are the reference for duplicates at the same time stamp.
  auto remember = [&] {
    if (same_time) {
      for (int i = 0; i < obs_.n && last_obs_.n < kMaxRows; ++i)
        last_obs_.rows[static_cast<size_t>(last_obs_.n++)] = obs_.rows[static_cast<size_t>(i)];
    } else {
      last_obs_ = obs_;
    }
  };

  const bool outage = state_.initialised && epoch.t - state_.t > options_.max_gap;
  if (!state_.initialised || outage) {
    uint64_t used = 0;
    double residual = kNaN;
    if (!initialise(epoch, used, residual)) {
      if (!outage) {
        ++counters_.waiting;
        out.event = TrackEvent::kWaitingForInit;
        out.message = "waiting for a one-shot fix to initialise from";
        return out;
      }
      // Lost after an outage and no fix to restart from: coast (P grows with the gap) and let the
      // open gate take the next measurements.
      state_.initialised = true;
    } else {
      if (outage) {
        ++counters_.reinit_outage;
        flags |= fix_flag::kReinitialised;
      }
      remember();
      record_restart();
      ++counters_.fixes;
      out.event = TrackEvent::kFix;
      out.fix = make_fix(epoch, used, residual, std::popcount(used), 0, flags);
      return out;
    }
  }

  const double dt = std::max(0.0, epoch.t - state_.t);
  const bool was_open = gate_.open;
  predict(state_, motion_, dt);
  state_.t = std::max(state_.t, epoch.t);
  SmootherStep step;
  if (options_.record_steps) step = {dt, state_.x, {}, state_.P, {}, false};
  UpdateStats st;
  switch (options_.filter) {
    case FilterKind::kKf:
      update_kf(epoch, dt, st);
      break;
    case FilterKind::kEkf:
      if (options_.update == UpdateMode::kBatch)
        update_ekf_batch(dt, st);
      else
        update_ekf_sequential(dt, st);
      break;
    case FilterKind::kUkf:
      update_ukf(dt, st);
      break;
  }
  remember();
  monitor_.push(st.rows, st.outliers, st.nis);
  counters_.rows += st.rows;
  counters_.accepted += st.accepted;
  counters_.gated += st.gated;
  counters_.downweighted += st.downweighted;
  // The gate opening means most rows disagreed with the track for a while (a manoeuvre the motion
  // model could not follow, an outage, a long NLOS spell): restart from the epoch's one-shot fix
  // where there is one, else keep the gate open so that the filter can re-converge by itself.
  const bool opened = gate_.open && !was_open && options_.reinit_on_gate_open;
  const bool lost = opened || !covariance_ok(state_) || monitor_.diverged(options_.divergence);
  if (lost) {
    uint64_t used = 0;
    double residual = kNaN;
    if (initialise(epoch, used, residual)) {
      record_restart();
      ++counters_.reinit_divergence;
      ++counters_.fixes;
      out.event = TrackEvent::kFix;
      out.fix =
          make_fix(epoch, used, residual, std::popcount(used), 0,
                   flags | fix_flag::kReinitialised | (opened ? fix_flag::kGateOpen : fix_flag::kDiverged));
      return out;
    }
    if (!opened) flags |= fix_flag::kDiverged;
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
  const double residual = st.accepted > 0 ? std::sqrt(st.residual_sq / std::max(1, st.accepted)) : kNaN;
  if (options_.record_steps) {
    step.x_upd = state_.x;
    step.p_upd = state_.P;
    steps_.push_back(step);
  }
  ++counters_.fixes;
  out.event = TrackEvent::kFix;
  out.fix = make_fix(epoch, st.used, residual, std::popcount(st.used), st.iterations, flags);
  return out;
}

}  // namespace rtls::track
