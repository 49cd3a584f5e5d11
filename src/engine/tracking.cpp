#include "rtls/engine/tracking.hpp"

#include <fmt/format.h>

#include <map>
#include <vector>

#include "rtls/engine/lag_window.hpp"
#include "rtls/track/tracker_manager.hpp"

namespace rtls::engine {

std::string TrackingStats::summary() const {
  const auto& c = totals;
  return fmt::format(
      "{} epochs of {} tag(s) -> {} fixes ({} coasted, {} with the gate open); rows {} accepted {} gated {} "
      "down-weighted {} impossible {}; re-initialised {} after an outage, {} after a divergence; {} starts "
      "rejected by the "
      "epochs after them, {} fixes before a start was confirmed; skipped {} before initialisation, {} going "
      "back in time, {} duplicated ({} duplicated rows)",
      c.epochs, tags, c.fixes, c.coasted, c.gate_open, c.rows, c.accepted, c.gated, c.downweighted,
      c.impossible, c.reinit_outage, c.reinit_divergence, c.rejected_starts, c.unconfirmed, c.waiting,
      c.backwards, c.duplicate_epochs, c.duplicate_rows);
}

namespace {

// Replaces each held fix's position and covariance by the tag's smoothed state, step k for the
// tag's k-th fix (the tracker records one step per fix).
void smooth_held(const track::TrackerManager& manager, const track::TrackerOptions& options,
                 std::vector<Fix>& held, const std::function<void(const Fix&)>& on_fix) {
  struct Smoothed {
    std::vector<track::SmoothedState> states;
    const std::vector<track::SmootherStep>* steps = nullptr;  // the filter's P of each fix
    size_t next = 0;
    track::TrackState view;  // the tag's state layout (dims, fixed z) to read positions through
  };
  std::map<std::string, Smoothed, std::less<>> smoothed;
  const track::MotionModel motion = options.motion_model();
  manager.for_each([&](const std::string& tag, const track::Tracker& t) {
    Smoothed& s = smoothed[tag];
    s.view = t.state();
    s.steps = &t.steps();
    track::rts_smooth(t.steps(), motion, t.state(), s.states);
  });
  for (Fix& f : held) {
    auto it = smoothed.find(f.tag);
    if (it != smoothed.end() && it->second.next < it->second.states.size()) {
      Smoothed& s = it->second;
      // What the fix's covariance held beyond the filter's P (honest_covariance.hpp) stays.
      s.view.P = (*s.steps)[s.next].p_upd;
      const Mat3 extra = f.cov - s.view.position_cov();
      const track::SmoothedState& st = s.states[s.next++];
      s.view.x = st.x;
      s.view.P = st.P;
      f.p = s.view.position();
      f.cov = s.view.position_cov() + (extra.allFinite() ? extra : Mat3::Zero());
      f.flags |= fix_flag::kSmoothed;
    }
    if (on_fix) on_fix(f);
  }
}

track::TrackerOptions with_steps(track::TrackerOptions o) {
  if (o.smooth_lag > 0) o.record_steps = true;
  return o;
}

}  // namespace

struct TrackingRun::Impl {
  Impl(const AnchorSet& anchors, const track::TrackerOptions& o, std::function<void(const Fix&)> f,
       std::function<void(const TrackSkip&)> k)
      : options(with_steps(o)),
        lagged(o.smooth_lag > 0),
        manager(options, anchors),
        on_fix(std::move(f)),
        on_skip(std::move(k)) {}
  void emit(std::vector<Fix>& fixes) {
    for (const Fix& f : fixes)
      if (on_fix) on_fix(f);
    fixes.clear();
  }
  track::TrackerOptions options;
  bool lagged;
  track::TrackerManager manager;
  std::function<void(const Fix&)> on_fix;
  std::function<void(const TrackSkip&)> on_skip;
  std::vector<Fix> held;                                  // offline smoothing: every fix, in the order made
  std::map<std::string, LagWindow, std::less<>> windows;  // fixed lag, per tag
  std::vector<Fix> ready;                                 // scratch
};

TrackingRun::TrackingRun(const AnchorSet& anchors, const track::TrackerOptions& options,
                         std::function<void(const Fix&)> on_fix,
                         std::function<void(const TrackSkip&)> on_skip)
    : impl_(std::make_unique<Impl>(anchors, options, std::move(on_fix), std::move(on_skip))) {}

TrackingRun::~TrackingRun() = default;

void TrackingRun::process(const Epoch& e) {
  Impl& m = *impl_;
  const track::TrackOutput out = m.manager.process(e);
  if (out.event == track::TrackEvent::kFix) {
    if (m.lagged) {
      LagWindow& w = m.windows.try_emplace(e.tag, m.options).first->second;
      w.push(out.fix, *m.manager.find(e.tag), m.ready);
      m.emit(m.ready);
    } else if (m.options.record_steps) {
      m.held.push_back(out.fix);
    } else if (m.on_fix) {
      m.on_fix(out.fix);
    }
  } else if (m.on_skip) {
    m.on_skip({e.t, e.tag, out.event, out.message});
  }
}

TrackingStats TrackingRun::finish() {
  Impl& m = *impl_;
  if (m.lagged) {
    for (auto& [tag, w] : m.windows) {
      w.flush(*m.manager.find(tag), m.ready);
      m.emit(m.ready);
    }
  } else if (m.options.record_steps) {
    smooth_held(m.manager, m.options, m.held, m.on_fix);
    m.held.clear();
  }
  TrackingStats s;
  s.tags = m.manager.tags();
  s.totals = m.manager.totals();
  m.manager.for_each([&](const std::string& tag, const track::Tracker& t) {
    const track::TrackState& st = t.state();
    if (st.n_bias == 0) return;
    std::vector<double> b(static_cast<size_t>(st.n_bias));
    for (int i = 0; i < st.n_bias; ++i) b[static_cast<size_t>(i)] = st.x(st.bias_at + i);
    s.anchor_biases.emplace_back(tag, std::move(b));
  });
  m.manager.for_each([&](const std::string& tag, const track::Tracker& t) {
    std::vector<TrackingStats::LearnedNoise> k;
    for (int i = 0; i < track::kKinds; ++i)
      if (t.noise().rows_seen(i) > 0)
        k.push_back({std::string(kind_name(static_cast<size_t>(i))), t.noise().scale(i), t.honesty().rho(i)});
    if (!k.empty()) s.noise_scales.emplace_back(tag, std::move(k));
  });
  return s;
}

TrackingStats track_epochs(std::span<const Epoch> epochs, const AnchorSet& anchors,
                           const track::TrackerOptions& options,
                           const std::function<void(const Fix&)>& on_fix,
                           const std::function<void(const TrackSkip&)>& on_skip) {
  TrackingRun run(anchors, options, on_fix, on_skip);
  for (const Epoch& e : epochs) run.process(e);
  return run.finish();
}

}  // namespace rtls::engine
