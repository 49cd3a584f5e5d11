// Alerts on site time, evaluated only where something is due: many quiet tags cost nothing per
// tick, and an alert starts and ends exactly when its condition does.
#include "rtls/serve/live_state.hpp"

#include <gtest/gtest.h>

namespace rtls::serve {
namespace {

Site site() {
  Site s;
  s.name = "lab";
  s.anchors = AnchorSet({{"A0", {0, 0, 0}}, {"A1", {10, 0, 0}}, {"A2", {0, 10, 0}}});
  return s;
}

Fix fix(const std::string& tag, double t, const Vec3& p) {
  Fix f;
  f.tag = tag;
  f.t = t;
  f.p = p;
  f.cov = Mat3::Identity() * 0.01;
  return f;
}

TEST(LiveState, ManyQuietTagsCostNothingPerEvaluation) {
  AlertOptions o;
  o.no_motion_after = 30;
  o.lost_after = 10;
  LiveState state(site(), o);
  for (int k = 0; k < 5000; ++k) state.on_fix(fix("T" + std::to_string(k), 100.0, {1, 1, 1}), -1, 0.01, 0.0);
  EXPECT_TRUE(state.evaluate_alerts().empty());
  EXPECT_EQ(state.last_evaluated(), 0u);
  EXPECT_EQ(state.tag_count(), 5000u);
  // One tag moves the site clock 12 s on: every other tag is now lost, each exactly once.
  state.on_fix(fix("T0", 112.0, {5, 5, 1}), -1, 0.01, 0.0);
  const auto changes = state.evaluate_alerts();
  EXPECT_EQ(changes.size(), 4999u);
  EXPECT_EQ(state.last_evaluated(), 4999u);
  for (const Alert& a : changes) EXPECT_EQ(a.kind, "lost");
  EXPECT_TRUE(state.evaluate_alerts().empty());
  EXPECT_EQ(state.last_evaluated(), 0u) << "active alerts end with a fix, not by polling";
  EXPECT_EQ(state.active_alerts().size(), 4999u);
}

TEST(LiveState, AlertsStartAndEndWithTheirConditions) {
  AlertOptions o;
  o.no_motion_after = 5;
  o.no_motion_radius = 0.5;
  o.lost_after = 10;
  LiveState state(site(), o);
  state.on_fix(fix("A", 0.0, {1, 1, 1}), -1, 0.01, 0.0);
  state.on_fix(fix("B", 0.0, {2, 2, 1}), -1, 0.01, 0.0);
  for (int k = 1; k <= 6; ++k) {
    state.on_fix(fix("A", k, {1.1, 1, 1}), -1, 0.01, 0.0);      // A stays put
    state.on_fix(fix("B", k, {2.0 + k, 2, 1}), -1, 0.01, 0.0);  // B walks
  }
  auto changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].kind, "no_motion");
  EXPECT_EQ(changes[0].tag, "A");
  EXPECT_TRUE(changes[0].active);
  EXPECT_DOUBLE_EQ(changes[0].since, 0.0);
  state.on_fix(fix("A", 7.0, {3, 3, 1}), -1, 0.01, 0.0);  // A moves again
  changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_FALSE(changes[0].active);
  // B stops reporting. Its last fix does not move, so it is first "not moving" (5 s after its last
  // move), then lost once the site clock (A's fixes) is 10 s past its last fix, which ends the other.
  for (int k = 8; k <= 15; ++k) state.on_fix(fix("A", k, {3.0 + k, 3, 1}), -1, 0.01, 0.0);
  changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].kind, "no_motion");
  EXPECT_EQ(changes[0].tag, "B");
  state.on_fix(fix("A", 16.0, {30, 3, 1}), -1, 0.01, 0.0);
  changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[0].kind, "lost");
  EXPECT_TRUE(changes[0].active);
  EXPECT_EQ(changes[1].kind, "no_motion");
  EXPECT_FALSE(changes[1].active);
  state.on_fix(fix("B", 17.5, {9, 2, 1}), -1, 0.01, 0.0);
  changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].kind, "lost");
  EXPECT_FALSE(changes[0].active);
}

TEST(LiveState, ARemovedTagEndsItsAlertsAndLeaves) {
  AlertOptions o;
  o.lost_after = 1;
  LiveState state(site(), o);
  state.on_fix(fix("A", 0.0, {1, 1, 1}), -1, 0.01, 0.0);
  state.on_fix(fix("B", 5.0, {1, 1, 1}), -1, 0.01, 0.0);
  ASSERT_EQ(state.evaluate_alerts().size(), 1u);
  state.remove("A");
  const auto changes = state.evaluate_alerts();
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_FALSE(changes[0].active);
  EXPECT_NE(changes[0].message.find("forgotten"), std::string::npos);
  EXPECT_FALSE(state.tag("A"));
  EXPECT_EQ(state.tag_count(), 1u);
}

TEST(LiveState, RestoreSkipsBadIdsAndKeepsTheNewest) {
  LiveState state(site(), AlertOptions{});
  std::vector<StoredFix> rows;
  for (int k = 0; k < 10; ++k) rows.push_back({fix("T" + std::to_string(k), k, {1, 1, 1}), -1, 0.0});
  rows.push_back({fix("T\xff\xfe", 20, {1, 1, 1}), -1, 0.0});
  EXPECT_EQ(state.restore(rows, 4), 7u);
  EXPECT_EQ(state.tag_count(), 4u);
  for (int k = 6; k < 10; ++k) EXPECT_TRUE(state.tag("T" + std::to_string(k))) << k;
}

}  // namespace
}  // namespace rtls::serve
