// The enter / exit / dwell machine of ZoneTracker, fix by fix, in fix time (no clocks, no threads).
#include "rtls/serve/zone_events.hpp"

#include <gtest/gtest.h>

#include <random>

namespace rtls::serve {
namespace {

Fix fix_at(const std::string& tag, double t, const Vec3& p) {
  Fix f;
  f.tag = tag;
  f.t = t;
  f.p = p;
  return f;
}

Zone dock(double dwell = 0.0) {
  Zone z = Zone::box("dock", {0, 0, 0}, {4, 4, 3});
  z.dwell = dwell;
  return z;
}

struct Walk {
  ZoneTracker tracker;
  ZoneTracker::Update u;
  std::vector<ZoneEvent> events;
  explicit Walk(std::vector<Zone> zones, ZoneHysteresis h = {}) : tracker(std::move(zones), h) {}
  // One fix; returns the zones it reports.
  std::vector<std::string> step(const std::string& tag, double t, const Vec3& p) {
    tracker.on_fix(fix_at(tag, t, p), 0, u);
    events.insert(events.end(), u.events.begin(), u.events.end());
    return {u.inside.begin(), u.inside.end()};
  }
  int count(ZoneEventKind k) const {
    return static_cast<int>(
        std::count_if(events.begin(), events.end(), [&](const ZoneEvent& e) { return e.kind == k; }));
  }
};

using Names = std::vector<std::string>;

TEST(ZoneEvents, EnterAtTheFirstFixInsideExitAfterThreeFixesBeyondTheMargin) {
  Walk w({dock()});  // margin 0.5 m, 3 fixes
  EXPECT_EQ(w.step("T", 1, {-1, 2, 1}), Names{});
  EXPECT_EQ(w.step("T", 2, {0, 2, 1}), Names{"dock"});  // on the edge: inside (closed rule)
  ASSERT_EQ(w.events.size(), 1u);
  const ZoneEvent& e = w.events[0];
  EXPECT_EQ(e.kind, ZoneEventKind::kEnter);
  EXPECT_EQ(e.tag, "T");
  EXPECT_EQ(e.zone, "dock");
  EXPECT_EQ(e.t, 2.0);
  EXPECT_EQ(e.since, 2.0);
  EXPECT_EQ(e.p, Vec3(0, 2, 1));
  EXPECT_EQ(e.reason, "");
  EXPECT_EQ(w.step("T", 3, {2, 2, 1}), Names{"dock"});
  EXPECT_EQ(w.step("T", 4, {4.5, 2, 1}), Names{"dock"});   // 0.5 m out: within the margin
  EXPECT_EQ(w.step("T", 5, {4.75, 2, 1}), Names{"dock"});  // beyond: 1
  EXPECT_EQ(w.step("T", 6, {5, 2, 1}), Names{"dock"});     // 2
  EXPECT_EQ(w.step("T", 7, {4.25, 2, 1}), Names{"dock"});  // back within the margin: the count restarts
  EXPECT_EQ(w.step("T", 8, {6, 2, 1}), Names{"dock"});     // 1
  EXPECT_EQ(w.step("T", 9, {6, 2, 1}), Names{"dock"});     // 2
  EXPECT_EQ(w.events.size(), 1u);
  EXPECT_EQ(w.step("T", 10, {7, 2, 1}), Names{});  // 3: out
  ASSERT_EQ(w.events.size(), 2u);
  const ZoneEvent& x = w.events[1];
  EXPECT_EQ(x.kind, ZoneEventKind::kExit);
  EXPECT_EQ(x.t, 10.0);
  EXPECT_EQ(x.since, 2.0);
  EXPECT_EQ(x.p, Vec3(7, 2, 1));
  EXPECT_EQ(x.reason, "left");
  EXPECT_EQ(w.tracker.zones_of("T"), Names{});
  // above the zone counts as outside too (height 3 m, margin 0.5 m)
  w.step("T", 11, {2, 2, 1});
  for (int k = 0; k < 3; ++k) w.step("T", 12 + k, {2, 2, 4});
  EXPECT_EQ(w.count(ZoneEventKind::kEnter), 2);
  EXPECT_EQ(w.count(ZoneEventKind::kExit), 2);
  EXPECT_EQ(w.events.back().t, 14.0);
}

TEST(ZoneEvents, DwellIsSentOncePerStayAtTheFirstFixAfterTheDwellTime) {
  Walk w({dock(10.0)});
  for (int k = 0; k <= 30; ++k) w.step("T", 100.0 + 0.75 * k, {1, 1, 1});  // enter at 100
  ASSERT_EQ(w.count(ZoneEventKind::kDwell), 1);
  const ZoneEvent& d = w.events[1];
  EXPECT_EQ(d.kind, ZoneEventKind::kDwell);
  EXPECT_EQ(d.t, 100.0 + 0.75 * 14);  // 10.5 s: the first fix at or after 10 s
  EXPECT_EQ(d.since, 100.0);
  // leave and come back: a new stay dwells again
  for (int k = 0; k < 3; ++k) w.step("T", 130.0 + k, {9, 9, 1});
  for (int k = 0; k < 12; ++k) w.step("T", 140.0 + k, {1, 1, 1});
  EXPECT_EQ(w.count(ZoneEventKind::kDwell), 2);
  EXPECT_EQ(w.events.back().t, 150.0);
  EXPECT_EQ(w.events.back().since, 140.0);
}

// A tag standing on the edge x = 4 with ±0.3 m of noise: with the margin it enters once and stays.
TEST(ZoneEvents, NoFlappingOnTheBoundaryWithNoise) {
  auto walk = [](ZoneHysteresis h) {
    Walk w({dock()}, h);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> noise(-0.3, 0.3);
    for (int k = 0; k < 2000; ++k) w.step("T", k * 0.1, {4 + noise(rng), 2 + noise(rng), 1});
    return std::pair(w.count(ZoneEventKind::kEnter), w.count(ZoneEventKind::kExit));
  };
  EXPECT_EQ(walk({}), std::pair(1, 0));
  // Without hysteresis the same walk flaps, which is what the rule is for.
  const auto [enters, exits] = walk({0.0, 1});
  EXPECT_GT(enters, 200);
  EXPECT_GE(exits, enters - 1);
  // One wild fix (a multipath outlier 10 m away) is not an exit either.
  Walk w({dock()});
  w.step("T", 0, {2, 2, 1});
  w.step("T", 1, {14, 2, 1});
  w.step("T", 2, {3.5, 2, 1});
  w.step("T", 3, {14, 2, 1});
  w.step("T", 4, {14, 2, 1});
  EXPECT_EQ(w.count(ZoneEventKind::kExit), 0);
}

TEST(ZoneEvents, ALostTagLeavesItsZonesSayingSoUnlessANewerFixCame) {
  Walk w({dock(), Zone::box("yard", {-10, -10, 0}, {10, 10, 3})});
  w.step("T", 5, {1, 1, 1});
  w.step("U", 5, {9, 9, 1});
  ASSERT_EQ(w.events.size(), 3u);  // T enters dock and yard, U the yard
  std::vector<ZoneEvent> lost;
  w.tracker.on_lost("T", 5.0, 15.0, lost);
  ASSERT_EQ(lost.size(), 2u);
  EXPECT_EQ(lost[0].zone, "dock");
  EXPECT_EQ(lost[1].zone, "yard");
  for (const ZoneEvent& e : lost) {
    EXPECT_EQ(e.kind, ZoneEventKind::kExit);
    EXPECT_EQ(e.reason, "lost");
    EXPECT_EQ(e.t, 15.0);
    EXPECT_EQ(e.since, 5.0);
    EXPECT_EQ(e.p, Vec3(1, 1, 1));  // the last known position
  }
  EXPECT_EQ(w.tracker.zones_of("T"), Names{});
  // U sent a fix after the alert was decided (the threads raced): it is not lost any more.
  w.step("U", 16, {9, 9, 1});
  lost.clear();
  w.tracker.on_lost("U", 5.0, 15.0, lost);
  EXPECT_TRUE(lost.empty());
  EXPECT_EQ(w.tracker.zones_of("U"), Names{"yard"});
  // T comes back inside: a new enter.
  w.events.clear();
  EXPECT_EQ(w.step("T", 40, {1, 1, 1}), (Names{"dock", "yard"}));
  EXPECT_EQ(w.count(ZoneEventKind::kEnter), 2);
}

TEST(ZoneEvents, EditsKeepTagsInReplacedZonesAndDeletionsSendExits) {
  Walk w({dock()});
  w.step("T", 1, {1, 1, 1});
  w.step("U", 1, {3, 3, 1});
  ASSERT_EQ(w.events.size(), 2u);
  // shrink the dock to x ≤ 2: T stays, U is now 1 m out and leaves after three fixes, no new enter
  EXPECT_FALSE(w.tracker.put(Zone::box("dock", {0, 0, 0}, {2, 4, 3})));
  for (int k = 0; k < 3; ++k) {
    w.step("T", 2 + k, {1, 1, 1});
    w.step("U", 2 + k, {3, 3, 1});
  }
  ASSERT_EQ(w.events.size(), 3u);
  EXPECT_EQ(w.events[2].tag, "U");
  EXPECT_EQ(w.events[2].kind, ZoneEventKind::kExit);
  EXPECT_EQ(w.events[2].t, 4.0);
  EXPECT_TRUE(w.tracker.put(Zone::box("gate", {0, 0, 0}, {1, 1, 3})));
  EXPECT_EQ(w.tracker.zones()->zones.size(), 2u);
  std::vector<ZoneEvent> deleted;
  EXPECT_FALSE(w.tracker.remove("nope", 9.0, deleted));
  EXPECT_TRUE(w.tracker.remove("dock", 9.0, deleted));
  ASSERT_EQ(deleted.size(), 1u);
  EXPECT_EQ(deleted[0].tag, "T");
  EXPECT_EQ(deleted[0].reason, "deleted");
  EXPECT_EQ(deleted[0].t, 9.0);
  EXPECT_EQ(deleted[0].p, Vec3(1, 1, 1));
  EXPECT_EQ(w.step("T", 10, {1, 1, 1}), Names{"gate"});
  EXPECT_EQ(w.events.back().kind, ZoneEventKind::kEnter);
  EXPECT_EQ(w.events.back().zone, "gate");
}

TEST(ZoneEvents, AFixWithoutAPositionChangesNothing) {
  Walk w({dock()});
  w.step("T", 1, {1, 1, 1});
  for (int k = 0; k < 5; ++k) EXPECT_EQ(w.step("T", 2 + k, nan_vec3()), Names{"dock"});
  EXPECT_EQ(w.events.size(), 1u);
  w.step("T", 8, {1, 1, 1});
  EXPECT_EQ(w.events.size(), 1u);
  Walk fresh({dock()});
  EXPECT_EQ(fresh.step("T", 1, nan_vec3()), Names{});
  EXPECT_TRUE(fresh.events.empty());
}

TEST(ZoneEvents, EventJsonHasEveryField) {
  const ZoneEvent e{ZoneEventKind::kExit, "FF\"1", "dock", 12.5, {1.25, -2, 3}, 1, 2.0, "lost"};
  EXPECT_EQ(
      zone_event_json(e, "lab", "main"),
      R"({"type":"zone_event","event":"exit","site":"lab","tag":"FF\"1","zone":"dock","t":12.500000,)"
      R"("since":2.000000,"duration":10.500,"position":[1.2500,-2.0000,3.0000],"floor":1,"reason":"lost",)"
      R"("instance":"main"})");
  const ZoneEvent enter{ZoneEventKind::kEnter, "T", "dock", 1, {0, 0, 0}, -1, 1, ""};
  EXPECT_NE(zone_event_json(enter, "lab", "main").find(R"("event":"enter")"), std::string::npos);
  EXPECT_NE(zone_event_json(enter, "lab", "main").find(R"("reason":null)"), std::string::npos);
}

}  // namespace
}  // namespace rtls::serve
