#include "rtls/calib/aoa_correction.hpp"

#include <gtest/gtest.h>

#include "rtls/core/constants.hpp"
#include "rtls/models/aoa_model.hpp"
#include "rtls/solve/aoa_rays.hpp"

namespace rtls::calib {
namespace {

TEST(AoaCorrection, CorrectionVectorIsTheMeanOffsetAndZeroesIt) {
  const std::vector<ReferenceSample> s = {{Vec3(1.1, 2.0, 0.7), Vec3(1, 2, 1)},
                                          {Vec3(3.3, 0.9, 1.1), Vec3(3, 1, 1)},
                                          {Vec3(-0.2, 4.4, 1.3), Vec3(0, 4, 1)}};
  const Vec3 kv = correction_vector(s);
  EXPECT_NEAR(kv.x(), (0.1 + 0.3 - 0.2) / 3, 1e-12);
  EXPECT_NEAR(kv.y(), (0.0 - 0.1 + 0.4) / 3, 1e-12);
  EXPECT_NEAR(kv.z(), (-0.3 + 0.1 + 0.3) / 3, 1e-12);
  Vec3 mean = Vec3::Zero();  // AC-11: after subtracting kv the mean offset is zero
  for (const auto& r : s) mean += (r.estimate - kv) - r.truth;
  EXPECT_LT(mean.norm(), 1e-12);
  EXPECT_EQ(correction_vector({}), Vec3::Zero());
}

// The paper's AB pair (Table 1) with biased angles: the offset of a fix grows with its distance from
// the sensors, so one vector cannot remove it everywhere; the region-based correction can.
TEST(AoaCorrection, RegionCorrectionBeatsTheSingleVectorOnHeldOutPoints) {
  const Vec3 a(11.0, 7.5, 4.0), b(0.0, 7.5, 4.0);
  const double bias[4] = {deg2rad(1.5), deg2rad(1.0), deg2rad(-1.0), deg2rad(1.5)};  // θA φA θB φB
  auto fix = [&](const Vec3& p) {
    const auto pa = models::predict_aoa(p, a).value, pb = models::predict_aoa(p, b).value;
    const Vec3 ua = models::aoa_direction(pa.x() + bias[0], pa.y() + bias[1]);
    const Vec3 ub = models::aoa_direction(pb.x() + bias[2], pb.y() + bias[3]);
    return aoa::ray_midpoint(a, ua, b, ub).p;
  };
  std::vector<ReferenceSample> train, test;
  int k = 0;
  for (double x = 1.0; x <= 10.0; x += 1.5)
    for (double y = 0.5; y <= 6.5; y += 1.0)
      for (double z = 0.5; z <= 2.0; z += 0.75)
        (k++ % 2 ? test : train).push_back({fix(Vec3(x, y, z)), Vec3(x, y, z)});
  const std::vector<Vec3> sensors = {a, b};
  const Vec3 kv = correction_vector(train);
  const RegionCorrection rc = fit_region_correction(train, sensors, 4);
  ASSERT_EQ(rc.kv.size(), 4u);
  double none = 0, global = 0, region = 0;
  for (const auto& s : test) {
    none += (s.estimate - s.truth).norm() / static_cast<double>(test.size());
    global += (s.estimate - kv - s.truth).norm() / static_cast<double>(test.size());
    region += (rc.correct(s.estimate) - s.truth).norm() / static_cast<double>(test.size());
  }
  std::printf("held-out mean offset: none %.3f m, correction vector %.3f m, region-based %.3f m\n", none,
              global, region);
  EXPECT_LT(global, none);
  EXPECT_LT(region, 0.8 * global);
  // The region offsets grow with distance from the sensors.
  EXPECT_GT(rc.kv.back().norm(), rc.kv.front().norm());
}

}  // namespace
}  // namespace rtls::calib
