// The tracking pipeline on real logs against their ground truth (bounds the code achieves, with
// margin; docs/tracking.md has the full tables): Bielefeld m2r (TWR, 2D) and UTIL traj13 (TDoA3,
// 3D over the airborne part), filtered and smoothed offline.
#include <gtest/gtest.h>

#include <algorithm>
#include <utility>

#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/engine/tracking.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/track_io.hpp"
#include "support/test_support.hpp"

namespace rtls {
namespace {

struct TrackRun {
  std::vector<Fix> fixes;
  engine::TrackingStats stats;
};

TrackRun track_file(const std::filesystem::path& anchors_path, const std::filesystem::path& input,
                    track::TrackerOptions o, double window) {
  io::Diagnostics diag(io::Policy::kLenient);
  const AnchorSet anchors = io::read_anchors(anchors_path, diag);
  const auto records = io::read_measurements(input, anchors, diag);
  engine::GroupingOptions g;
  g.window = window;
  const auto epochs = engine::group_epochs(records, diag, g);
  TrackRun r;
  r.stats = engine::track_epochs(
      epochs, anchors, o, [&](const Fix& f) { r.fixes.push_back(f); }, nullptr);
  return r;
}

TEST(TrackRealData, BielefeldM2rEkfUkfAndKfAgainstVicon) {
  const auto data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto lab = data / "bielefeld-twr" / "lab";
  io::Diagnostics diag(io::Policy::kStrict);
  const auto truth = io::read_track(lab / "m2r.vicon.csv", diag);
  double rmse[3];
  for (int k = 0; k < 3; ++k) {
    track::TrackerOptions o;
    o.filter = k == 0 ? track::FilterKind::kEkf : k == 1 ? track::FilterKind::kUkf : track::FilterKind::kKf;
    o.solve.fixed_height = 0.57;
    const TrackRun r = track_file(lab / "anchors_vicon_fit.csv", lab / "m2r.ranges.csv", o, 0.0);
    ASSERT_EQ(r.fixes.size(), 690u);
    const auto est = eval::track_from_fixes(r.fixes);
    eval::EvalOptions eo;
    eo.dims = eval::Dims::k2d;
    const auto rep = eval::evaluate(est, truth, eo);
    EXPECT_EQ(rep.pooled.n, 662);
    rmse[k] = rep.pooled.rmse_2d;
  }
  // Measured: EKF 0.100, UKF 0.100, KF(gn) 0.119 m; one-shot gn 0.122, the author's best 0.141.
  EXPECT_LT(rmse[0], 0.110);
  EXPECT_LT(rmse[1], 0.110);
  EXPECT_LT(rmse[2], 0.125);
  EXPECT_NEAR(rmse[0] / rmse[1], 1.0, 0.1) << "EKF ≈ UKF";
}

TEST(TrackRealData, UtilTraj13TdoaEkfHoldsOverTheAirbornePart) {
  const auto data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "util-tdoa";
  io::Diagnostics diag(io::Policy::kStrict);
  auto truth = io::read_track(dir / "0425-traj13.gt.csv", diag);
  std::erase_if(truth, [](const eval::TrackPoint& p) { return !(p.p.z() > 0.3); });
  track::TrackerOptions o;
  o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.solve.noise.tdoa_sigma = 0.3;
  const TrackRun r = track_file(dir / "anchors.csv", dir / "0425-traj13.tdoa.csv", o, 0.05);
  const auto rep = eval::evaluate(eval::track_from_fixes(r.fixes), truth);
  ASSERT_EQ(rep.dims, 3);
  EXPECT_GT(rep.pooled.n, 700);
  // Measured: median 0.317 m, RMSE 0.41 m (heavy-tailed, per-anchor-biased differences).
  EXPECT_LT(rep.pooled.median_3d, 0.36);
  EXPECT_LT(rep.pooled.rmse_3d, 0.50);
  EXPECT_LE(r.stats.totals.reinit_divergence, 10);

  // Offline RTS smoothing of the same run: measured median 0.263 m, RMSE 0.325 m.
  o.record_steps = true;
  const TrackRun sm = track_file(dir / "anchors.csv", dir / "0425-traj13.tdoa.csv", o, 0.05);
  ASSERT_EQ(sm.fixes.size(), r.fixes.size());
  const auto srep = eval::evaluate(eval::track_from_fixes(sm.fixes), truth);
  EXPECT_LT(srep.pooled.median_3d, 0.29);
  EXPECT_LT(srep.pooled.median_3d, rep.pooled.median_3d - 0.03);
  EXPECT_LT(srep.pooled.rmse_3d, rep.pooled.rmse_3d);
}

TEST(TrackRealData, UtilTraj2WithTheDefaultsLearnsItsNoiseAndReportsAnHonestCovariance) {
  // A TDOA2 flight with the library's defaults (no σ given): the filter learns the TDOA σ, and then
  // flags what is unusual, where the same filter held at the configured 0.10 m flags 43 % of its fixes
  // high_residual; its reported covariance covers far more of the error than P alone. Scored at the
  // tag antenna (the devkit's lever arm on the body pose).
  const auto data = test::shared_data();
  if (data.empty()) GTEST_SKIP() << "shared data not found";
  const auto dir = data / "util-tdoa";
  io::Diagnostics diag(io::Policy::kStrict);
  io::TrackColumns antenna;
  antenna.lever = Vec3(-0.01245, 0.00127, 0.0908);
  auto truth = io::read_track(dir / "0425-traj2.gt.csv", diag, antenna);
  std::erase_if(truth, [](const eval::TrackPoint& p) { return !(p.p.z() > 0.3 + 0.0908); });
  ASSERT_GT(truth.size(), 1000u);
  auto run = [&](bool learn, bool honest) {
    track::TrackerOptions o;
    o.solve.noise.tdoa_noise = TdoaNoise::kIndependent;  // as --format util-tdoa sets it
    o.adaptive.enabled = learn;
    o.honest.enabled = honest;
    const TrackRun r = track_file(dir / "anchors.csv", dir / "0425-traj2.tdoa.csv", o, 0.05);
    auto rep = eval::evaluate(eval::track_from_fixes(r.fixes), truth);
    const auto high = std::count_if(r.fixes.begin(), r.fixes.end(),
                                    [](const Fix& f) { return (f.flags & fix_flag::kHighResidual) != 0; });
    return std::pair{rep, static_cast<double>(high) / static_cast<double>(r.fixes.size())};
  };
  const auto [def, def_high] = run(true, true);
  const auto [fixed, fixed_high] = run(false, true);
  const auto bare = run(true, false).first;
  ASSERT_EQ(def.dims, 3);
  EXPECT_GT(def.pooled.n, 550);
  // Measured: RMSE 0.223 m, median 0.195 m; held at σ 0.10 m: RMSE 0.208 m (this flight; over the
  // seven unseen flights the learned σ gives a median RMSE of 0.334 m against 0.371 m, docs/tracking.md).
  EXPECT_LT(def.pooled.rmse_3d, 0.26);
  EXPECT_LT(def.pooled.rmse_3d, 1.2 * fixed.pooled.rmse_3d);
  // Measured: 8.6 % of the fixes flagged high_residual, 43 % at the configured σ.
  EXPECT_LT(def_high, 0.15);
  EXPECT_GT(fixed_high, 0.3);
  // Measured: 98 % inside the reported 99 % ellipsoid, 15 % with the filter's P.
  EXPECT_GT(def.consistency.coverage_99, 0.9);
  EXPECT_LT(bare.consistency.coverage_99, 0.4);
  EXPECT_EQ(def.consistency.large_unflagged, 0);
}

}  // namespace
}  // namespace rtls
