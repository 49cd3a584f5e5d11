#include "rtls/calib/tag_assisted.hpp"

#include <gtest/gtest.h>

#include <random>

#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/eval/align.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/importers.hpp"
#include "support/test_support.hpp"

namespace rtls::calib {
namespace {

AnchorSet perturb(const AnchorSet& truth, double by, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Anchor> out;
  for (const Anchor& a : truth.all()) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    out.push_back({a.id, a.position + by * dir, a.antenna_delay});
  }
  return AnchorSet(std::move(out));
}

double rms_error(const AnchorSet& est, const AnchorSet& truth) {
  double ss = 0;
  for (int i = 0; i < truth.size(); ++i) ss += (est.position(i) - truth.position(i)).squaredNorm();
  return std::sqrt(ss / truth.size());
}

TEST(TagAssisted, SimulatedTdoaPathRecoversAnchorsShape) {
  const AnchorSet truth({{"0", Vec3(-3, -4, 0.2), 0},
                         {"1", Vec3(-3, 3.8, 2.9), 0},
                         {"2", Vec3(3.7, 3.6, 0.2), 0},
                         {"3", Vec3(4, -4.3, 3.2), 0},
                         {"4", Vec3(-3.1, -4.4, 3.0), 0},
                         {"5", Vec3(3.9, -3.9, 0.2), 0},
                         {"6", Vec3(4.1, 3.8, 3.1), 0},
                         {"7", Vec3(-3.1, 3.4, 0.2), 0}});
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 0.02);
  std::vector<Epoch> epochs;
  for (int k = 0; k < 150; ++k) {  // a helix through the volume
    const double t = 0.2 * k;
    const Vec3 p(2.0 * std::cos(0.3 * t), 2.0 * std::sin(0.3 * t), 1.0 + 0.6 * std::sin(0.11 * t));
    Epoch e;
    e.t = t;
    for (int i = 0; i < 8; ++i)
      for (int j = i + 1; j < 8; ++j)
        e.tdoas.push_back(
            {i, j, (p - truth.position(j)).norm() - (p - truth.position(i)).norm() + g(rng), 0.02});
    epochs.push_back(e);
  }
  const AnchorSet start = perturb(truth, 0.3, 5);
  TagAssistedOptions o;
  o.prior_sigma = 0.3;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  const TagAssistedResult r = refine_with_tag(start, epochs, o);
  ASSERT_TRUE(r.ok) << r.message;
  std::vector<Vec3> est, tru;
  for (int i = 0; i < 8; ++i) {
    est.push_back(r.anchors.position(i));
    tru.push_back(truth.position(i));
  }
  const auto tf = eval::fit_rigid(est, tru, eval::AlignMode::k3d);
  ASSERT_TRUE(tf.has_value());
  double shape = 0;
  for (int i = 0; i < 8; ++i) shape += (tf->apply(est[i]) - tru[i]).squaredNorm() / 8;
  std::printf("simulated: shape RMS %.3f m, raw RMS %.3f -> %.3f m\n", std::sqrt(shape),
              rms_error(start, truth), rms_error(r.anchors, truth));
  EXPECT_LT(std::sqrt(shape), 0.06);  // the shape is measured; only the gauge stays with the priors
  EXPECT_LT(rms_error(r.anchors, truth), 0.7 * rms_error(start, truth));
  EXPECT_LT(r.rms_after, r.rms_before);
  EXPECT_TRUE(r.anchor_cov[0].allFinite());
}

// UTIL flight 0425-traj13 (TDOA3), anchors perturbed by 0.3 m.
TEST(TagAssisted, UtilFlightFitsBetterButAnchorsDriftOnTheWeakMode) {
  const auto dir = test::shared_data() / "util-tdoa";
  if (!std::filesystem::exists(dir / "0425-traj13.tdoa.csv")) GTEST_SKIP() << "no UTIL data";
  io::Diagnostics diag;
  const AnchorSet survey = io::read_anchors(dir / "anchors.csv", diag);
  const AnchorSet start = perturb(survey, 0.3, 2021);
  TagAssistedOptions o;
  const auto records =
      io::read_measurements(dir / "0425-traj13.tdoa.csv", start, diag, io::Format::kUtilTdoa);
  const auto epochs = engine::group_epochs(records, diag, {0.1, engine::EpochTime::kMean});
  o.noise.tdoa_sigma = 0.15;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.min_height = 0.5;  // the ground phase is unusable (README)
  const TagAssistedResult r = refine_with_tag(start, epochs, o);
  ASSERT_TRUE(r.ok) << r.message;
  const double before = rms_error(start, survey), after = rms_error(r.anchors, survey);
  std::printf(
      "UTIL traj13: %d epochs, %d TDOAs; anchor RMS error %.3f -> %.3f m; residual RMS %.3f -> %.3f m\n",
      r.epochs_used, r.measurements_used, before, after, r.rms_before, r.rms_after);
  EXPECT_GT(r.epochs_used, 300);
  // What it achieves (docs/calibration.md): the flight fits better (residual RMS down), but the anchors
  // move *away* from the survey. The tag circles in the middle of the constellation, where moving every
  // anchor radially by the same amount leaves all TDOAs unchanged to first order; on that weak mode
  // the heavy-tailed, anchor-biased errors of real data decide. Pinned here so that a change is seen.
  EXPECT_LT(r.rms_after, 0.85 * r.rms_before);
  EXPECT_GT(after, before);
}

}  // namespace
}  // namespace rtls::calib
