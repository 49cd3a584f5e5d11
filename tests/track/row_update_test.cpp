// The tracker's pieces on their own: one row linearised against the state (H over position and bias
// columns, for every kind) against central differences of its innovation; the row judge's gate and
// weights; the supervisor's restart decisions.
#include "rtls/track/row_update.hpp"

#include <gtest/gtest.h>

#include "rtls/track/anchor_bias.hpp"
#include "rtls/track/motion_model.hpp"
#include "rtls/track/row_judge.hpp"
#include "rtls/track/supervisor.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

TEST(RowUpdate, JacobianOverTheWholeStateMatchesDifferencesForEveryKind) {
  const AnchorSet a = test::room();
  MotionModel m;
  TrackState s = initial_state(m, 0.0, Vec3(3.1, 4.2, 1.3), Mat3::Identity() * 0.01, 1.0, 2.0);
  ASSERT_TRUE(add_bias_states(s, a.size(), {0.2, 1e-4}, nullptr));
  for (int i = 0; i < a.size(); ++i) s.x(s.bias_at + i) = 0.01 * (i + 1);
  Epoch e;
  e.ranges.push_back({.anchor = 2, .range = 6.0});
  e.tdoas.push_back({.anchor_a = 1, .anchor_b = 6, .ddiff = 0.4});
  e.aoas.push_back({.sensor = 3, .azimuth = -0.8, .elevation = 2.0});
  e.heights.push_back({.z = 1.25});
  ObsList rows;
  collect_observations(e, a, NoiseModel{}, rows);
  ASSERT_EQ(rows.n, 5);
  for (int r = 0; r < rows.n; ++r) {
    const ScalarObs& o = rows.rows[static_cast<size_t>(r)];
    const RowLinearisation lin = linearise_row(o, a, s, s.x);
    ASSERT_TRUE(lin.valid);
    EXPECT_DOUBLE_EQ(lin.r, o.sigma * o.sigma);
    ASSERT_EQ(lin.h.size(), s.size());
    for (int c = 0; c < s.size(); ++c) {
      StateVec xp = s.x, xm = s.x;
      xp(c) += 1e-6;
      xm(c) -= 1e-6;
      // ν = z − h(x): ∂ν/∂x = −H.
      const double num = -(linearise_row(o, a, s, xp).nu - linearise_row(o, a, s, xm).nu) / 2e-6;
      EXPECT_NEAR(lin.h(c), num, 1e-6) << "row " << r << " state " << c;
    }
  }
}

TEST(RowJudge, GatesAndWeighsByTheNormalisedInnovation) {
  GateOptions g;
  GateState gate = initial_gate(g);
  const RowJudge huber(gate, g, Loss::kHuber, 2.0, 100.0);
  UpdateStats st;
  double w = 0;
  ASSERT_TRUE(huber(1.0, 0.01, w, st));
  EXPECT_DOUBLE_EQ(w, 1.0);
  ASSERT_TRUE(huber(-3.0, 0.01, w, st));
  EXPECT_DOUBLE_EQ(w, 2.0 / 3.0);
  EXPECT_EQ(st.downweighted, 1);
  EXPECT_FALSE(huber(50.0, 0.01, w, st));  // far outside the closed gate
  EXPECT_EQ(st.gated, 1);
  EXPECT_EQ(st.rows, 3);
  EXPECT_DOUBLE_EQ(st.nis, 1.0 + 9.0 + 100.0);  // clamped
  const RowJudge tukey(gate, g, Loss::kTukey, 2.0, 100.0);
  UpdateStats t;
  EXPECT_FALSE(tukey(2.5, 0.01, w, t));  // redescended to 0: not used
  EXPECT_EQ(t.gated, 1);
}

TEST(Supervisor, RestartDecisions) {
  MotionModel m;
  TrackState s = initial_state(m, 10.0, Vec3(1, 2, 1), Mat3::Identity() * 0.01, 1.0, 2.0);
  EXPECT_EQ(before_update(s, 10.5, 1.0), Restart::kNone);
  EXPECT_EQ(before_update(s, 11.5, 1.0), Restart::kOutage);
  DivergenceMonitor monitor;
  const DivergenceOptions d;
  EXPECT_EQ(after_update(false, true, s, monitor, d), Restart::kNone);
  EXPECT_EQ(after_update(true, true, s, monitor, d), Restart::kGateOpened);
  EXPECT_EQ(after_update(true, false, s, monitor, d), Restart::kNone);
  TrackState broken = s;
  broken.P(0, 0) = -1.0;
  EXPECT_EQ(after_update(false, true, broken, monitor, d), Restart::kDiverged);
  for (int k = 0; k < d.window; ++k) monitor.push(8, 8, 8 * 50.0);
  EXPECT_EQ(after_update(false, true, s, monitor, d), Restart::kDiverged);
}

}  // namespace
}  // namespace rtls::track
