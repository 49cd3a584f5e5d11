// A (re)start is a hypothesis (TrackerOptions::confirm): its fixes are flagged unconfirmed until the
// next epochs agree with it, and a restart they contradict is redone from the epoch at hand.
#include <gtest/gtest.h>

#include <random>

#include "rtls/track/tracker.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

Vec3 ghost_circle(double t) { return {5 + 2.5 * std::cos(0.3 * t), 4 + 2.0 * std::sin(0.3 * t), 1.2}; }

struct GhostFlight {
  int large = 0;            ///< fixes more than 1 m off
  int large_unflagged = 0;  ///< of those, without any fix_flag::kSuspect bit
  int late_large = 0;       ///< fixes more than 0.5 m off from 1 s after the ghost
  int unconfirmed = 0;      ///< fixes flagged unconfirmed
  TrackCounters counters;
};

// A tag circling for 40 s, ranged by eight anchors (σ 5 cm) at 10 Hz, with an outage from 20 to 22 s.
// With `ghost`, the first three epochs after the outage are another position's ranges, consistent
// among themselves (a tag id read wrong, a reflection seen by every anchor): the consensus cannot
// tell, the epochs after them can.
GhostFlight fly_past_ghost(bool ghost, bool confirm, uint64_t seed) {
  const AnchorSet a = test::room();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  TrackerOptions o;
  o.solve.noise.range_sigma = 0.05;
  o.confirm.enabled = confirm;
  Tracker tr(o, a);
  GhostFlight f;
  for (int k = 0; k < 400; ++k) {
    const double t = 0.1 * k;
    if (t > 20.05 && t < 21.95) continue;
    const Vec3 p = ghost_circle(t);
    const bool ghosted = ghost && t > 21.9 && t < 22.25;
    const Vec3 seen = ghosted ? Vec3(p + Vec3(-3.0, 2.0, 0.5)) : p;
    Epoch e;
    e.t = t;
    e.tag = "T";
    for (int i = 0; i < a.size(); ++i) e.ranges.push_back({i, (seen - a.position(i)).norm() + noise(rng)});
    const TrackOutput out = tr.process(e);
    if (out.event != TrackEvent::kFix) continue;
    const double err = (out.fix.p - p).norm();
    f.unconfirmed += (out.fix.flags & fix_flag::kUnconfirmed) != 0;
    if (err > 1.0) {
      ++f.large;
      f.large_unflagged += (out.fix.flags & fix_flag::kSuspect) == 0;
    }
    f.late_large += t > 23.2 && err > 0.5;
  }
  f.counters = tr.counters();
  return f;
}

TEST(StartConfirmation, CleanStartsAreConfirmedAfterTheirProbation) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const GhostFlight f = fly_past_ghost(false, true, seed);
    EXPECT_EQ(f.counters.rejected_starts, 0) << seed;
    EXPECT_EQ(f.counters.reinit_outage, 1) << seed;
    // The first start and the restart after the outage: each flagged until its 5th filtered epoch.
    EXPECT_EQ(f.unconfirmed, 2 * ConfirmOptions{}.epochs) << seed;
    EXPECT_EQ(f.counters.unconfirmed, f.unconfirmed) << seed;
    EXPECT_EQ(f.large, 0) << seed;
  }
}

TEST(StartConfirmation, ARestartTheNextEpochsContradictIsRedone) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const GhostFlight checked = fly_past_ghost(true, true, seed);
    const GhostFlight unchecked = fly_past_ghost(true, false, seed);
    EXPECT_GE(checked.counters.rejected_starts, 1) << seed;
    EXPECT_EQ(checked.large_unflagged, 0) << seed;  // every fix near the ghost says it is unconfirmed
    EXPECT_EQ(checked.late_large, 0) << seed;       // and the track is back within a second
    EXPECT_GT(unchecked.large, checked.large) << seed;
  }
}

}  // namespace
}  // namespace rtls::track
