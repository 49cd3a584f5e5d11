#include "rtls/sim/simulate.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "rtls/sim/propagation.hpp"
#include "rtls/sim/schemes.hpp"

namespace rtls::sim {

namespace {

struct Slot {
  double t = 0.0;
  int tag = 0;
  bool collided = false;
};

// When each tag measures: TWR rounds and AoA sets on a fixed grid, tags interleaved in the period;
// TDOA blinks at the rate with a random jitter, and ALOHA collisions between overlapping blinks.
std::vector<Slot> schedule(const Scenario& s, double duration, std::mt19937_64& rng) {
  std::vector<Slot> slots;
  const double period = 1.0 / s.scheme.rate;
  const int n_tags = static_cast<int>(s.tags.size());
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  const bool blinks = s.scheme.kind == SchemeKind::kTdoa;
  for (int k = 0; k < n_tags; ++k) {
    const double phase = period * k / n_tags;
    for (long i = 0;; ++i) {
      double t = phase + static_cast<double>(i) * period;
      if (blinks) t += s.scheme.blink_jitter * period * u(rng);
      if (t > duration) break;
      if (t < 0.0) continue;
      slots.push_back({t, k});
    }
  }
  std::stable_sort(slots.begin(), slots.end(), [](const Slot& a, const Slot& b) { return a.t < b.t; });
  if (blinks && s.scheme.aloha)
    for (size_t i = 1; i < slots.size(); ++i)
      if (slots[i].t - slots[i - 1].t < s.scheme.frame_duration && slots[i].tag != slots[i - 1].tag)
        slots[i].collided = slots[i - 1].collided = true;
  return slots;
}

}  // namespace

SimOutput simulate(const Scenario& s, const SimOptions& o) {
  const double duration = o.duration > 0.0 ? o.duration : s.duration;
  SimOutput out;
  // The solver gets the surveyed positions (an auto-positioning or total-station error included).
  for (const AnchorSpec& a : s.anchors) {
    out.anchors.add({a.id, a.position + a.survey_error, a.antenna_delay});
    out.true_anchors.add({a.id, a.position, a.antenna_delay});
  }

  // Independent streams: the schedule, the trajectories and each clock get seeds derived from the
  // scenario seed, so that adding a tag does not change another tag's path.
  std::seed_seq seq{o.seed, uint64_t{0x5157}};
  std::mt19937_64 master(seq);
  std::mt19937_64 sched_rng(master());
  std::vector<Trajectory> paths;
  for (const TagSpec& t : s.tags) paths.emplace_back(t.trajectory, s.site.floors, duration, master());
  std::vector<Clock> anchor_clocks, tag_clocks;
  for (const AnchorSpec& a : s.anchors) anchor_clocks.emplace_back(a.clock, master());
  for (const TagSpec& t : s.tags) tag_clocks.emplace_back(t.clock, master());
  std::mt19937_64 rng(master());

  const Propagation propagation(s, o.seed);
  SchemeContext ctx{s, propagation, anchor_clocks, tag_clocks, rng, &out.diagnostics};

  std::mt19937_64 survey_diag_rng(master());  // drawn last from master: no other stream moves
  if (s.scheme.inter_anchor_rounds > 0)
    out.inter_anchor = inter_anchor_ranges(ctx, s.scheme.inter_anchor_rounds, &out.inter_anchor_diagnostics,
                                           &survey_diag_rng);

  const auto slots = schedule(s, duration, sched_rng);
  std::vector<Body> bodies;
  double next_report = 0.0;
  for (size_t n = 0; n < slots.size(); ++n) {
    const Slot& slot = slots[n];
    const int k = slot.tag;
    const TagSpec& tag = s.tags[static_cast<size_t>(k)];
    const Vec3 p = paths[static_cast<size_t>(k)].position(slot.t);
    out.truth.push_back({slot.t, tag.id, p});
    ++out.counts.scheduled;
    if (slot.collided) {
      ++out.counts.collided;
      continue;
    }
    // Every carried tag's body at this instant (other people shadow this tag too).
    bodies.clear();
    for (size_t j = 0; j < s.tags.size(); ++j) {
      const CarrierSpec& c = s.tags[j].carrier;
      if (!c.enabled) continue;
      const Vec3 q = j == static_cast<size_t>(k) ? p : paths[j].position(slot.t);
      bodies.push_back(propagation.body(static_cast<int>(j), q, paths[j].heading(slot.t, c.heading)));
    }
    Epoch e;
    e.t = slot.t;
    e.tag = tag.id;
    const Vec3 antenna = p + tag.antenna_offset;
    switch (s.scheme.kind) {
      case SchemeKind::kTwr:
        e.ranges = twr_round(ctx, k, antenna, slot.t, bodies);
        break;
      case SchemeKind::kTdoa:
        e.tdoas = tdoa_blink_at(ctx, k, antenna, slot.t, bodies);
        break;
      case SchemeKind::kAoa:
        e.aoas = aoa_set(ctx, k, antenna, slot.t, bodies);
        break;
    }
    // The barometer reads with the radio epoch (a lost epoch has no time stamp to carry it).
    if (tag.barometer.enabled && e.count() > 0) {
      std::normal_distribution<double> baro(0.0, tag.barometer.sigma);
      e.heights.push_back({.z = antenna.z() + tag.barometer.bias + baro(rng), .sigma = tag.barometer.sigma});
    }
    if (e.count() == 0)
      ++out.counts.empty;
    else
      out.epochs.push_back(std::move(e));
    if (o.progress && slot.t >= next_report) {
      o.progress(slot.t / duration);
      next_report = slot.t + duration / 100.0;
    }
  }
  out.counts.lost_packets = ctx.lost_packets;
  out.counts.lost_weak = ctx.lost_weak;
  if (o.progress) o.progress(1.0);
  return out;
}

}  // namespace rtls::sim
