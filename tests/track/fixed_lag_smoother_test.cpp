// The fixed-lag smoother: each state equals the offline RTS over the steps up to the one that released
// it (exactly), lag 0 is the filter and an endless lag the offline smoother; through the tracking
// pipeline the error falls with the lag towards the offline smoother's, and fixes come out lag late.
#include "rtls/track/fixed_lag_smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rtls/engine/tracking.hpp"
#include "rtls/track/tracker_manager.hpp"
#include "track/track_room.hpp"

namespace rtls::track {
namespace {

// A circling tag ranged by the room's 8 anchors at 10 Hz, σ = 10 cm, with a 5 s outage (a restart).
struct LagTrack {
  AnchorSet anchors = test::room();
  std::vector<Vec3> truth;
  std::vector<Epoch> epochs;
  LagTrack() : epochs(test::circling_tag(anchors, 11, truth)) {}
  // Fixes of the pipeline with this lag (< 0: offline smoothing, 0: the filter), in emission order.
  std::vector<Fix> run(double lag) const {
    TrackerOptions o;
    o.accel_density = 0.1;
    o.record_steps = lag < 0;
    o.smooth_lag = std::max(0.0, lag);
    std::vector<Fix> out;
    engine::track_epochs(
        epochs, anchors, o, [&](const Fix& f) { out.push_back(f); }, nullptr);
    return out;
  }
  double rms(const std::vector<Fix>& fixes) const {
    double ss = 0;
    for (size_t k = 0; k < fixes.size(); ++k) ss += (fixes[k].p - truth[k]).squaredNorm();
    return std::sqrt(ss / static_cast<double>(fixes.size()));
  }
};

TEST(FixedLagSmoother, EachStateIsTheOfflineSmootherOverTheStepsUpToItsRelease) {
  const LagTrack track;
  TrackerOptions o;
  o.accel_density = 0.1;
  o.record_steps = true;
  TrackerManager manager(o, track.anchors);
  std::vector<double> times;
  for (const Epoch& e : track.epochs)
    if (manager.process(e).event == TrackEvent::kFix) times.push_back(e.t);
  const Tracker& t = *manager.find("T");
  const std::vector<SmootherStep>& steps = t.steps();
  ASSERT_EQ(steps.size(), times.size());
  const MotionModel m = o.motion_model();
  for (const double lag : {0.0, 0.35, 1.0, 1e9}) {
    FixedLagSmoother s(lag);
    std::vector<SmoothedState> ready;
    std::vector<size_t> released_at;  // index of the push that released each state
    for (size_t k = 0; k < steps.size(); ++k) {
      const size_t before = ready.size();
      s.push(times[k], steps[k], m, t.state(), ready);
      for (size_t r = before; r < ready.size(); ++r) released_at.push_back(k);
      EXPECT_LE(s.held(), static_cast<size_t>(lag / 0.1 + 2)) << "the window holds lag × rate steps";
    }
    s.flush(m, t.state(), ready);
    while (released_at.size() < ready.size()) released_at.push_back(steps.size() - 1);
    ASSERT_EQ(ready.size(), steps.size());
    std::vector<SmoothedState> offline;
    for (size_t k = 0; k < steps.size(); k += 7) {
      const size_t j = released_at[k];
      EXPECT_GE(times[j], std::min(times[k] + lag, times.back()) - 1e-12);
      rts_smooth(std::span<const SmootherStep>(steps.data(), j + 1), m, t.state(), offline);
      EXPECT_LT((Eigen::VectorXd(ready[k].x) - Eigen::VectorXd(offline[k].x)).norm(), 1e-9)
          << lag << " " << k;
      EXPECT_LT((Eigen::MatrixXd(ready[k].P) - Eigen::MatrixXd(offline[k].P)).norm(), 1e-9)
          << lag << " " << k;
      if (lag == 0.0) {
        EXPECT_LT((Eigen::VectorXd(ready[k].x) - Eigen::VectorXd(steps[k].x_upd)).norm(), 1e-12);
      }
    }
  }
}

TEST(FixedLagSmoother, ThePipelineGainsWithTheLagAndEmitsLate) {
  const LagTrack track;
  const std::vector<Fix> filtered = track.run(0.0), offline = track.run(-1.0);
  const double ef = track.rms(filtered), eo = track.rms(offline);
  double previous = ef;
  for (const double lag : {0.2, 0.5, 1.0, 3.0}) {
    const std::vector<Fix> lagged = track.run(lag);
    ASSERT_EQ(lagged.size(), filtered.size());
    for (size_t k = 0; k < lagged.size(); ++k) {
      EXPECT_DOUBLE_EQ(lagged[k].t, filtered[k].t);
      EXPECT_NE(lagged[k].flags & fix_flag::kSmoothed, 0u);
      EXPECT_LE(lagged[k].cov.trace(), filtered[k].cov.trace() * (1.0 + 1e-9));
    }
    const double e = track.rms(lagged);
    std::printf("lag %.1f s: RMS %.4f m (filter %.4f, offline %.4f)\n", lag, e, ef, eo);
    EXPECT_LT(e, previous + 1e-6) << lag;
    previous = e;
  }
  // A long lag is the offline smoother up to the last seconds of each segment.
  EXPECT_LT(previous, eo * 1.02);
  EXPECT_LT(track.rms(track.run(1.0)), ef - 0.5 * (ef - eo)) << "1 s should give most of the gain";
}

}  // namespace
}  // namespace rtls::track
