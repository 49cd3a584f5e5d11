#include "rtls/calib/tag_assisted.hpp"

#include <gtest/gtest.h>

#include <random>

#include "anchor_scoring.hpp"

namespace rtls::calib {
namespace {

using test::perturb;
using test::rms_error;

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
  const double shape = test::shape_error(r.anchors, truth);
  std::printf("simulated: shape RMS %.3f m, raw RMS %.3f -> %.3f m\n", shape, rms_error(start, truth),
              rms_error(r.anchors, truth));
  EXPECT_LT(shape, 0.06);  // the shape is measured; only the gauge stays with the priors
  EXPECT_LT(rms_error(r.anchors, truth), 0.7 * rms_error(start, truth));
  EXPECT_LT(r.rms_after, r.rms_before);
  EXPECT_TRUE(r.anchor_cov[0].allFinite());
  o.systematic_error = 0.005;  // a quarter of the noise: white noise here, nothing systematic
  const TagAssistedResult m = refine_with_tag(start, epochs, o);
  ASSERT_TRUE(m.ok) << m.message;
  std::printf("simulated, systematic 5 mm: %d modes moved; shape %.3f m, raw %.3f m\n", m.modes_kept,
              test::shape_error(m.anchors, truth), rms_error(m.anchors, truth));
}

}  // namespace
}  // namespace rtls::calib
