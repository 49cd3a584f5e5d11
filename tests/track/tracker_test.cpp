// The tracker on simulated streams: NEES / NIS consistency by Monte Carlo, and the bad streams of the
// issue (NLOS burst, 5 s outage, time going backwards, duplicated measurement, a lost filter), plus
// many tags at once.
#include "rtls/track/tracker.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <random>

#include "rtls/track/kalman_update.hpp"
#include "rtls/track/tracker_manager.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

using test::room;

// A tag on a circle (radius 2 m around (5, 4, 1.5), 0.5 rad/s) at 10 Hz.
Vec3 circle(double t) {
  return {5 + 2 * std::cos(0.5 * t), 4 + 2 * std::sin(0.5 * t), 1.5 + 0.2 * std::sin(0.3 * t)};
}

Epoch range_epoch(const AnchorSet& a, double t, const Vec3& p, double sigma, std::mt19937_64& rng,
                  std::string tag = "0") {
  std::normal_distribution<double> n(0.0, sigma);
  Epoch e;
  e.t = t;
  e.tag = std::move(tag);
  for (int i = 0; i < a.size(); ++i)
    e.ranges.push_back({i, (p - a.position(i)).norm() + n(rng), sigma, 1.0, kNaN});
  return e;
}

Epoch tdoa_epoch(const AnchorSet& a, double t, const Vec3& p, double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, sigma);
  Epoch e;
  e.t = t;
  e.tag = "0";
  for (int i = 0; i < a.size(); ++i) {
    const int j = (i + 1) % a.size();
    e.tdoas.push_back(
        {i, j, (p - a.position(j)).norm() - (p - a.position(i)).norm() + n(rng), sigma, 1.0, kNaN});
  }
  return e;
}

TrackerOptions base(FilterKind f) {
  TrackerOptions o;
  o.filter = f;
  o.accel_density = 0.1;
  // The simulated differences have independent noise (the ring of pairs 0-1 … 7-0 would make the
  // correlated model of the one-shot initialisation singular).
  o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;
  return o;
}

TEST(Tracker, EkfNeesAndNisAreConsistentOnAConstantVelocityTrack) {
  // Truth sampled from the CV model itself (q = 0.5 m²/s³), 8 ranges σ = 5 cm, gate and robust
  // weighting off: mean NEES → 6 (state size), mean NIS per row → 1.
  const AnchorSet a = room();
  TrackerOptions o = base(FilterKind::kEkf);
  o.accel_density = 0.5;
  o.gate.enabled = false;
  o.robust = Loss::kNone;
  o.divergence.enabled = false;
  const MotionModel m = o.motion_model();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  double nees = 0.0;
  int count = 0;
  for (int run = 0; run < 40; ++run) {
    Tracker tr(o, a);
    StateVec x(6);
    x << 5, 4, 1.5, 0.5, -0.3, 0.0;
    StateMat f, q;
    transition(m, 0.1, f);
    process_noise(m, 0.1, q);
    const StateMat lq = Eigen::LLT<StateMat>(q).matrixL();
    for (int k = 0; k < 80; ++k) {
      if (k > 0) {
        StateVec w(6);
        for (int i = 0; i < 6; ++i) w(i) = n01(rng);
        x = f * x + lq * w;
      }
      const auto out = tr.process(range_epoch(a, 0.1 * k, x.head(3), 0.05, rng));
      ASSERT_EQ(out.event, TrackEvent::kFix);
      if (k < 20) continue;  // initial transient from the one-shot fix with zero velocity
      const StateVec err = tr.state().x - x;
      nees += err.dot(tr.state().P.ldlt().solve(err));
      ++count;
    }
  }
  nees /= count;
  EXPECT_GT(nees, 6.0 * 0.85);
  EXPECT_LT(nees, 6.0 * 1.15);
}

double track_error(FilterKind f, bool tdoa, double* max_err = nullptr) {
  const AnchorSet a = room();
  Tracker tr(base(f), a);
  std::mt19937_64 rng(3);
  double sum = 0.0, mx = 0.0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.1 * k;
    const auto out =
        tr.process(tdoa ? tdoa_epoch(a, t, circle(t), 0.05, rng) : range_epoch(a, t, circle(t), 0.05, rng));
    if (out.event != TrackEvent::kFix || k < 20) continue;
    const double e = (out.fix.p - circle(t)).norm();
    sum += e * e;
    mx = std::max(mx, e);
    ++n;
  }
  if (max_err) *max_err = mx;
  return std::sqrt(sum / n);
}

TEST(Tracker, EkfAndUkfTrackRangesAndTdoasAndAgree) {
  const double ekf_r = track_error(FilterKind::kEkf, false), ukf_r = track_error(FilterKind::kUkf, false);
  const double ekf_t = track_error(FilterKind::kEkf, true), ukf_t = track_error(FilterKind::kUkf, true);
  // One-shot GN on the same stream: about 0.08 m (z is weakly observed near the room's edge).
  EXPECT_LT(ekf_r, 0.065);
  EXPECT_LT(ekf_t, 0.12);
  EXPECT_NEAR(ukf_r / ekf_r, 1.0, 0.1);
  EXPECT_NEAR(ukf_t / ekf_t, 1.0, 0.1);
}

TEST(Tracker, NlosBurstIsGatedAndTheTrackHolds) {
  const AnchorSet a = room();
  Tracker tr(base(FilterKind::kEkf), a);
  std::mt19937_64 rng(11);
  int gated = 0;
  double worst = 0.0;
  for (int k = 0; k < 150; ++k) {
    const double t = 0.1 * k;
    Epoch e = range_epoch(a, t, circle(t), 0.05, rng);
    const bool burst = k >= 60 && k < 80;  // 2 s of +1.5 m on anchor 2 (body blocking)
    if (burst) e.ranges[2].range += 1.5;
    const auto out = tr.process(e);
    ASSERT_EQ(out.event, TrackEvent::kFix);
    if (burst && (out.fix.flags & fix_flag::kGated)) ++gated;
    if (k > 20) worst = std::max(worst, (out.fix.p - circle(t)).norm());
  }
  EXPECT_GE(gated, 18);
  EXPECT_LT(worst, 0.25);
}

TEST(Tracker, OutageOfFiveSecondsReinitialisesAndFlagsIt) {
  const AnchorSet a = room();
  Tracker tr(base(FilterKind::kUkf), a);
  std::mt19937_64 rng(5);
  bool flagged = false;
  for (int k = 0; k < 200; ++k) {
    if (k >= 80 && k < 130) continue;  // 5 s without measurements
    const double t = 0.1 * k;
    const auto out = tr.process(range_epoch(a, t, circle(t), 0.05, rng));
    ASSERT_EQ(out.event, TrackEvent::kFix);
    if (k == 130) {
      flagged = (out.fix.flags & fix_flag::kReinitialised) != 0;
      EXPECT_LT((out.fix.p - circle(t)).norm(), 0.2);
    }
    if (k > 135) {
      EXPECT_LT((out.fix.p - circle(t)).norm(), 0.2) << k;
    }
  }
  EXPECT_TRUE(flagged);
  EXPECT_EQ(tr.counters().reinit_outage, 1);
}

TEST(Tracker, TimeGoingBackwardsIsSkippedAndCounted) {
  const AnchorSet a = room();
  Tracker tr(base(FilterKind::kEkf), a);
  std::mt19937_64 rng(9);
  for (int k = 0; k < 30; ++k) tr.process(range_epoch(a, 0.1 * k, circle(0.1 * k), 0.05, rng));
  const StateVec before = tr.state().x;
  const auto out = tr.process(range_epoch(a, 1.0, circle(1.0), 0.05, rng));
  EXPECT_EQ(out.event, TrackEvent::kTimeBackwards);
  EXPECT_EQ(tr.state().x, before);
  EXPECT_EQ(tr.counters().backwards, 1);
  const auto next = tr.process(range_epoch(a, 3.0, circle(3.0), 0.05, rng));
  EXPECT_EQ(next.event, TrackEvent::kFix);
  EXPECT_LT((next.fix.p - circle(3.0)).norm(), 0.2);
}

TEST(Tracker, DuplicatedMeasurementsAreDroppedSoTheResultIsUnchanged) {
  const AnchorSet a = room();
  Tracker clean(base(FilterKind::kEkf), a), dup(base(FilterKind::kEkf), a);
  std::mt19937_64 rng(21);
  for (int k = 0; k < 40; ++k) {
    const Epoch e = range_epoch(a, 0.1 * k, circle(0.1 * k), 0.05, rng);
    clean.process(e);
    Epoch d = e;
    if (k == 25) d.ranges.push_back(e.ranges[3]);  // one record twice in the file
    const auto out = dup.process(d);
    if (k == 25) {
      EXPECT_TRUE(out.fix.flags & fix_flag::kDuplicate);
    }
    if (k == 30) {
      EXPECT_EQ(dup.process(d).event, TrackEvent::kDuplicate);  // the whole epoch again
    }
  }
  EXPECT_LT((clean.state().x - dup.state().x).norm(), 1e-12);
  EXPECT_EQ(dup.counters().duplicate_epochs, 1);
}

TEST(Tracker, LostFilterIsDetectedAndReinitialised) {
  // The tag is carried 4 m away at once (a teleport the motion model cannot follow): the gate
  // rejects everything, opens, and the divergence window re-initialises from a one-shot fix.
  const AnchorSet a = room();
  Tracker tr(base(FilterKind::kEkf), a);
  std::mt19937_64 rng(4);
  bool recovered = false;
  int flagged = 0;
  for (int k = 0; k < 120; ++k) {
    const double t = 0.1 * k;
    const Vec3 p = k < 50 ? circle(t) : Vec3(circle(t) + Vec3(4, 0, 0));
    const auto out = tr.process(range_epoch(a, t, p, 0.05, rng));
    ASSERT_EQ(out.event, TrackEvent::kFix);
    if (out.fix.flags & (fix_flag::kReinitialised | fix_flag::kGateOpen)) ++flagged;
    if (k > 90) recovered = (out.fix.p - p).norm() < 0.2;
  }
  EXPECT_GT(flagged, 0);
  EXPECT_TRUE(recovered);
}

TEST(Tracker, PhysicallyImpossibleDifferencesNeverReachTheFilter) {
  const AnchorSet a = room();
  Tracker tr(base(FilterKind::kEkf), a);
  std::mt19937_64 rng(1);
  for (int k = 0; k < 20; ++k) tr.process(tdoa_epoch(a, 0.1 * k, circle(0.1 * k), 0.05, rng));
  Epoch e = tdoa_epoch(a, 2.0, circle(2.0), 0.05, rng);
  e.tdoas[0].ddiff = 50.0;  // longer than any baseline
  const auto out = tr.process(e);
  EXPECT_EQ(tr.counters().impossible, 1);
  EXPECT_LT((out.fix.p - circle(2.0)).norm(), 0.2);
}

TEST(TrackerManager, TagsAreTrackedIndependently) {
  const AnchorSet a = room();
  TrackerManager mgr(base(FilterKind::kEkf), a);
  Tracker solo(base(FilterKind::kEkf), a);
  std::mt19937_64 r1(2), r2(2), r3(8);
  for (int k = 0; k < 50; ++k) {
    const double t = 0.1 * k;
    mgr.process(range_epoch(a, t, circle(t), 0.05, r1, "A"));
    mgr.process(range_epoch(a, t + 0.05, Vec3(2, 2, 1), 0.05, r3, "B"));
    solo.process(range_epoch(a, t, circle(t), 0.05, r2, "A"));
  }
  EXPECT_EQ(mgr.tags(), 2);
  EXPECT_LT((mgr.find("A")->state().x - solo.state().x).norm(), 1e-12);
  EXPECT_LT((mgr.find("B")->state().position() - Vec3(2, 2, 1)).norm(), 0.12);
}

}  // namespace
}  // namespace rtls::track

namespace rtls::track {
namespace {

TEST(Tracker, EkfAndUkfTrackAoaRowsAcrossTheAzimuthWrap) {
  // Three ceiling sensors; the tag circles sensor "c" so its azimuth wraps through ±π every lap.
  const AnchorSet a({{"a", {0, 0, 3}, 0}, {"b", {10, 0, 3}, 0}, {"c", {5, 4, 3}, 0}});
  std::mt19937_64 rng(13);
  std::normal_distribution<double> n(0.0, 0.01);
  for (FilterKind f : {FilterKind::kEkf, FilterKind::kUkf}) {
    TrackerOptions o = base(f);
    Tracker tr(o, a);
    double sum = 0.0;
    int count = 0;
    for (int k = 0; k < 200; ++k) {
      const double t = 0.1 * k;
      const Vec3 p = circle(t);
      Epoch e;
      e.t = t;
      e.tag = "0";
      for (int i = 0; i < a.size(); ++i) {
        const Vec3 d = p - a.position(i);
        e.aoas.push_back({i, std::atan2(d.y(), d.x()) + n(rng),
                          std::atan2(d.head<2>().norm(), d.z()) + n(rng), 0.01, 1.0, kNaN});
      }
      const auto out = tr.process(e);
      ASSERT_EQ(out.event, TrackEvent::kFix) << k;
      if (k < 20) continue;
      sum += (out.fix.p - p).squaredNorm();
      ++count;
    }
    EXPECT_LT(std::sqrt(sum / count), 0.06) << static_cast<int>(f);
    EXPECT_EQ(tr.counters().reinit_divergence, 0);
  }
}

TEST(Tracker, NormalisedInnovationsOfAConsistentFilterAverageOne) {
  // NIS of every row against the predicted state (computed here with the layer's functions),
  // on a track sampled from the model with the filter's own noise: mean e² → 1.
  const AnchorSet a = room();
  TrackerOptions o = base(FilterKind::kEkf);
  o.accel_density = 0.5;
  o.gate.enabled = false;
  o.robust = Loss::kNone;
  o.divergence.enabled = false;
  const MotionModel m = o.motion_model();
  std::mt19937_64 rng(17);
  std::normal_distribution<double> n01(0.0, 1.0);
  double nis = 0.0;
  int rows = 0;
  for (int run = 0; run < 20; ++run) {
    Tracker tr(o, a);
    StateVec x(6);
    x << 4, 3, 1.2, -0.4, 0.3, 0.0;
    StateMat f, q;
    transition(m, 0.1, f);
    process_noise(m, 0.1, q);
    const StateMat lq = Eigen::LLT<StateMat>(q).matrixL();
    for (int k = 0; k < 60; ++k) {
      if (k > 0) {
        StateVec w(6);
        for (int i = 0; i < 6; ++i) w(i) = n01(rng);
        x = f * x + lq * w;
      }
      const Epoch e = range_epoch(a, 0.1 * k, x.head(3), 0.05, rng);
      if (k >= 20) {
        TrackState s = tr.state();
        predict(s, m, e.t - s.t);
        // The sequential filter sees each row against the state updated by the rows before it.
        for (const auto& r : e.ranges) {
          const auto pr = models::predict_range(s.position(), a.position(r.anchor));
          StateRow h = StateRow::Zero(6);
          h.head(3) = pr.jacobian;
          const double nu = r.range - pr.value;
          const double S = innovation_variance(s, h, 0.0025);
          nis += nu * nu / S;
          ++rows;
          scalar_update(s, h, nu, 0.0025);
        }
      }
      tr.process(e);
    }
  }
  EXPECT_NEAR(nis / rows, 1.0, 0.1);
}

}  // namespace
}  // namespace rtls::track

namespace rtls::track {
namespace {

double drop_anchor_two(const Epoch& epoch, int meas, void*) {
  // Ranges come first in the measurement order, so meas indexes epoch.ranges here.
  return epoch.ranges[static_cast<size_t>(meas)].anchor == 2 ? 0.0 : 1.0;
}

TEST(Tracker, WeightHookScalesOrRemovesMeasurementsBeforeTheGate) {
  // An NLOS classifier that knows anchor 2 is blocked: with the hook the burst never reaches the
  // gate (no `gated` flag, anchor 2 not among the fix's anchors).
  const AnchorSet a = room();
  TrackerOptions o = base(FilterKind::kEkf);
  o.weight_hook = &drop_anchor_two;
  Tracker tr(o, a);
  std::mt19937_64 rng(11);
  for (int k = 0; k < 80; ++k) {
    const double t = 0.1 * k;
    Epoch e = range_epoch(a, t, circle(t), 0.05, rng);
    if (k >= 40) e.ranges[2].range += 1.5;
    const auto out = tr.process(e);
    ASSERT_EQ(out.event, TrackEvent::kFix);
    if (k < 40) continue;
    EXPECT_FALSE(out.fix.flags & fix_flag::kGated) << k;
    EXPECT_EQ(std::count(out.fix.anchors.begin(), out.fix.anchors.end(), "2"), 0);
    EXPECT_EQ(out.fix.n_meas, 7);
    EXPECT_LT((out.fix.p - circle(t)).norm(), 0.2);
  }
}

}  // namespace
}  // namespace rtls::track
