#include "rtls/calib/anchor_calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <random>

#include "calib/calib_sim.hpp"
#include "rtls/calib/mds.hpp"

namespace rtls::calib {
namespace {

using test::eight_anchors;
using test::gauge012;
using test::survey;

const CalibratedAnchor& at(const CalibrationResult& r, size_t i) {
  const CalibratedAnchor* a = r.find(std::to_string(i));
  if (a == nullptr) throw std::runtime_error("no anchor " + std::to_string(i));
  return *a;
}

TEST(Mds, ClassicalRecoversDistancesExactly) {
  const auto a = eight_anchors();
  Eigen::MatrixXd d(8, 8);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) d(i, j) = (a[i] - a[j]).norm();
  const MdsResult m = classical_mds(d);
  ASSERT_TRUE(m.ok);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) EXPECT_NEAR((m.x.row(i) - m.x.row(j)).norm(), d(i, j), 1e-9);
}

TEST(Mds, SmacofFitsIncompleteMatrix) {
  std::mt19937_64 rng(1);
  const auto ranges = survey(eight_anchors(), 0.0, rng, {{0, 2}, {1, 3}, {4, 6}, {5, 7}});
  const RangeGraph g = build_range_graph(ranges, 0.05);
  const MdsResult m = mds_initialise(g);
  ASSERT_TRUE(m.ok) << m.message;
  EXPECT_LT(m.stress, 1e-3);  // a start only: the least squares finish it
}

TEST(AnchorCalibration, NoiseFreeExactInFreeGauge) {
  std::mt19937_64 rng(2);
  const auto truth = eight_anchors();
  const auto ranges = survey(truth, 0.0, rng, {{0, 2}, {1, 3}});
  CalibrationOptions o;
  o.origin = "0";
  o.x_axis = "1";
  o.plane = "2";
  const CalibrationResult r = calibrate_anchors(ranges, o);
  ASSERT_TRUE(r.ok) << r.message;
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  ASSERT_EQ(r.anchors.size(), 8u);
  for (size_t i = 0; i < 8; ++i) EXPECT_LT((at(r, i).position - expected[i]).norm(), 1e-6) << i;
  EXPECT_EQ(r.flagged, 0);
  EXPECT_LT(r.rms_residual, 1e-8);
  EXPECT_EQ(r.gauge_kind, GaugeKind::kFree);
  // Gauge: origin fixed, x-axis y, z fixed, plane z fixed → zero variance there.
  EXPECT_EQ(r.anchors[0].cov.norm(), 0.0);
  EXPECT_EQ(r.anchors[1].cov(1, 1), 0.0);
  EXPECT_GT(r.anchors[1].cov(0, 0), 0.0);
}

TEST(AnchorCalibration, GaugeAnchorsLeftOpenAreTheFirstOnesNotNamed) {
  // The fire-rescue procedure names +X and the plane only (anchor 4 on +X, 2 in the plane): the
  // origin is then the first anchor of the file that is neither, not one of the named ones.
  std::mt19937_64 rng(3);
  const auto truth = eight_anchors();
  const auto ranges = survey(truth, 0.0, rng, {});
  CalibrationOptions o;
  o.x_axis = std::string(1, '4');
  o.plane = std::string(1, '2');
  const CalibrationResult r = calibrate_anchors(ranges, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.gauge, "origin '0', +X through '4', XY plane through '2' (y > 0), others on z >= 0");
  const auto expected = to_free_gauge(truth, 0, 4, 2);
  for (size_t i = 0; i < 8; ++i) EXPECT_LT((at(r, i).position - expected[i]).norm(), 1e-6) << i;
  EXPECT_EQ(r.anchors[0].id, "0") << "anchors stay in file order";
  // Only the x axis named, and it is the first anchor: the origin and the plane move past it.
  CalibrationOptions x0;
  x0.x_axis = std::string(1, '0');
  const CalibrationResult r0 = calibrate_anchors(ranges, x0);
  ASSERT_TRUE(r0.ok) << r0.message;
  EXPECT_EQ(r0.gauge, "origin '1', +X through '0', XY plane through '2' (y > 0), others on z >= 0");
}

TEST(AnchorCalibration, KnownHeightsAndKnownPoints) {
  std::mt19937_64 rng(3);
  const auto truth = eight_anchors();
  const auto ranges = survey(truth, 0.0, rng);
  CalibrationOptions heights;
  for (int i = 0; i < 8; ++i) heights.priors.push_back({std::to_string(i), kNaN, kNaN, truth[i].z(), 0.0});
  const CalibrationResult rh = calibrate_anchors(ranges, heights);
  ASSERT_TRUE(rh.ok) << rh.message;
  EXPECT_EQ(rh.gauge_kind, GaugeKind::kKnownHeights);
  // Truth in this gauge: origin 0 at x = y = 0, 1 on +X; horizontal rotation only.
  const Vec3 o = truth[0];
  const Vec3 ex = Vec3(truth[1].x() - o.x(), truth[1].y() - o.y(), 0).normalized();
  const Vec3 ey = Vec3::UnitZ().cross(ex);
  for (int i = 0; i < 8; ++i) {
    const Vec3 d = truth[i] - o;
    const Vec3 e(d.dot(ex), d.dot(ey), truth[i].z());
    EXPECT_LT((at(rh, i).position - e).norm(), 1e-6) << i;
  }
  CalibrationOptions points;  // three surveyed anchors define the frame
  for (int i : {0, 3, 5, 6})
    points.priors.push_back({std::to_string(i), truth[i].x(), truth[i].y(), truth[i].z(), 0.0});
  const CalibrationResult rp = calibrate_anchors(ranges, points);
  ASSERT_TRUE(rp.ok) << rp.message;
  EXPECT_EQ(rp.gauge_kind, GaugeKind::kKnownPoints);
  for (size_t i = 0; i < 8; ++i) EXPECT_LT((at(rp, i).position - truth[i]).norm(), 1e-6) << i;
}

TEST(AnchorCalibration, AntennaDelaysWithFullMatrix) {
  std::mt19937_64 rng(4);
  const auto truth = eight_anchors();
  auto ranges = survey(truth, 0.0, rng);
  const double b[8] = {0.05, -0.02, 0.10, 0.0, 0.03, -0.04, 0.07, 0.01};
  for (auto& r : ranges) r.range += b[std::stoi(r.a)] + b[std::stoi(r.b)];
  CalibrationOptions o;
  o.estimate_delays = true;
  for (int i = 0; i < 8; ++i) o.priors.push_back({std::to_string(i), kNaN, kNaN, truth[i].z(), 0.0});
  const CalibrationResult r = calibrate_anchors(ranges, o);
  ASSERT_TRUE(r.ok) << r.message;
  for (size_t i = 0; i < 8; ++i) {
    EXPECT_NEAR(at(r, i).delay, b[i], 1e-6) << i;
    EXPECT_GT(at(r, i).delay_sigma, 0.0);
  }
  EXPECT_NEAR(r.anchor_set()[*r.anchor_set().find("2")].antenna_delay, 0.10 / 299792458.0, 1e-15);
}

TEST(AnchorCalibration, DelaysNotObservableIsReported) {
  std::mt19937_64 rng(5);
  const auto truth = eight_anchors();
  const std::vector<Vec3> five(truth.begin(), truth.begin() + 5);
  const auto ranges = survey(five, 0.0, rng);
  CalibrationOptions o;
  o.estimate_delays = true;
  const CalibrationResult r = calibrate_anchors(ranges, o);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("not"), std::string::npos) << r.message;
}

TEST(AnchorCalibration, BadInputMessages) {
  std::mt19937_64 rng(6);
  auto ranges = survey(eight_anchors(), 0.0, rng);
  // Anchor 7 keeps ranges to two anchors only.
  std::vector<InterAnchorRange> sparse;
  for (const auto& r : ranges)
    if (!(r.b == "7" && r.a != "0" && r.a != "1")) sparse.push_back(r);
  const CalibrationResult r1 = calibrate_anchors(sparse, {});
  EXPECT_FALSE(r1.ok);
  EXPECT_NE(r1.message.find("anchor '7' has ranges to only 2"), std::string::npos) << r1.message;
  CalibrationOptions o;
  o.origin = "nope";
  EXPECT_NE(calibrate_anchors(ranges, o).message.find("'nope'"), std::string::npos);
  const std::vector<InterAnchorRange> three = {{"a", "b", 1, 0, 0}, {"b", "c", 1, 0, 0}, {"a", "c", 1, 0, 0}};
  EXPECT_NE(calibrate_anchors(three, {}).message.find("at least four"), std::string::npos);
}

// The criterion: 8 anchors, σ = 5 cm, some pairs missing, two NLOS ranges +0.5 m. Heights are
// given (tape-measured): in the free 3D gauge the redundancy (25 ranges, 18 unknowns) is too small to
// isolate two 10σ outliers reliably (docs/calibration.md has both figures).
TEST(AnchorCalibration, MonteCarloCoverageAndNlosFlags) {
  const auto truth = eight_anchors();
  const auto expected = to_free_gauge(truth, 0, 1, 2);
  const std::vector<std::pair<int, int>> missing = {{0, 2}, {1, 3}, {4, 6}};
  const std::vector<test::PairBias> nlos = {{0, 5, 0.5}, {3, 6, 0.5}};
  std::mt19937_64 rng(20261213);
  // RTLS_CALIB_TRIALS and RTLS_CALIB_FREE_GAUGE=1 (no known heights) reproduce the docs' larger runs.
  const char* env_trials = std::getenv("RTLS_CALIB_TRIALS");
  const int trials = env_trials ? std::atoi(env_trials) : 150;
  const bool free_gauge = std::getenv("RTLS_CALIB_FREE_GAUGE") != nullptr;
  int coords = 0, inside = 0, both_flagged = 0, false_flags = 0;
  for (int t = 0; t < trials; ++t) {
    const auto ranges = survey(truth, 0.05, rng, missing, nlos);
    CalibrationOptions o = gauge012();
    o.one_sided = true;
    if (!free_gauge)
      for (size_t i = 0; i < 8; ++i)
        o.priors.push_back({std::to_string(i), kNaN, kNaN, expected[i].z(), 0.0});
    const CalibrationResult r = calibrate_anchors(ranges, o);
    ASSERT_TRUE(r.ok) << r.message;
    for (size_t i = 0; i < 8; ++i)
      for (int k = 0; k < 3; ++k) {
        const double s = std::sqrt(at(r, i).cov(k, k));
        if (s == 0) continue;  // gauge-held coordinate
        ++coords;
        inside += std::abs(at(r, i).position[k] - expected[i][k]) <= 3 * s;
      }
    int hits = 0;
    for (size_t k = 0; k < ranges.size(); ++k) {
      const bool biased =
          (ranges[k].a == "0" && ranges[k].b == "5") || (ranges[k].a == "3" && ranges[k].b == "6");
      if (r.ranges[k].flagged) (biased ? hits : false_flags) += 1;
    }
    both_flagged += hits == 2;
  }
  const double coverage = static_cast<double>(inside) / coords;
  RecordProperty("coverage_3sigma", std::to_string(coverage));
  EXPECT_GE(coverage, 0.99);
  EXPECT_GE(both_flagged, static_cast<int>(0.97 * trials));
  EXPECT_LE(false_flags, trials / 20);
  std::printf("3σ coverage %.4f, both NLOS flagged %d/%d, false flags %d\n", coverage, both_flagged, trials,
              false_flags);
}

}  // namespace
}  // namespace rtls::calib
