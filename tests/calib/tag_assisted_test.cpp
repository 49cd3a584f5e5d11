#include "rtls/calib/tag_assisted.hpp"

#include <gtest/gtest.h>

#include <random>

#include "anchor_scoring.hpp"

namespace rtls::calib {
namespace {

using test::perturb;
using test::rms_error;

struct Helix {
  AnchorSet truth;
  std::vector<Epoch> epochs;
};

Helix helix() {
  Helix h{AnchorSet({{"0", Vec3(-3, -4, 0.2), 0},
                     {"1", Vec3(-3, 3.8, 2.9), 0},
                     {"2", Vec3(3.7, 3.6, 0.2), 0},
                     {"3", Vec3(4, -4.3, 3.2), 0},
                     {"4", Vec3(-3.1, -4.4, 3.0), 0},
                     {"5", Vec3(3.9, -3.9, 0.2), 0},
                     {"6", Vec3(4.1, 3.8, 3.1), 0},
                     {"7", Vec3(-3.1, 3.4, 0.2), 0}}),
          {}};
  const AnchorSet& truth = h.truth;
  std::vector<Epoch>& epochs = h.epochs;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 0.02);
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
  return h;
}

TEST(TagAssisted, SimulatedTdoaPathRecoversAnchorsShape) {
  const Helix h = helix();
  const AnchorSet& truth = h.truth;
  const std::vector<Epoch>& epochs = h.epochs;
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

// Exact cases of the mode-limited move: a β no mode can beat holds every anchor at its start, and two
// flights without a motion model are the same problem as their concatenation.
TEST(TagAssisted, HoldsAllModesAndSplitsFlightsExactly) {
  const Helix h = helix();
  const AnchorSet start = perturb(h.truth, 0.3, 5);
  TagAssistedOptions o;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.systematic_error = 1e3;
  const TagAssistedResult held = refine_with_tag(start, h.epochs, o);
  ASSERT_TRUE(held.ok) << held.message;
  EXPECT_EQ(held.modes_kept, 0);
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(held.anchors.position(i), start.position(i));
    EXPECT_NEAR(held.anchor_cov[static_cast<size_t>(i)](0, 0), 0.09, 1e-9);  // the prior
  }
  o.systematic_error = 0;
  const TagAssistedResult one = refine_with_tag(start, h.epochs, o);
  const std::vector<std::vector<Epoch>> two{std::vector<Epoch>(h.epochs.begin(), h.epochs.begin() + 70),
                                            std::vector<Epoch>(h.epochs.begin() + 70, h.epochs.end())};
  const TagAssistedResult split = refine_with_tag(start, two, o);
  ASSERT_TRUE(one.ok && split.ok);
  EXPECT_EQ(split.epochs_used, one.epochs_used);
  EXPECT_EQ(split.flight.front(), 0);
  EXPECT_EQ(split.flight.back(), 1);
  for (int i = 0; i < 8; ++i) EXPECT_LT((split.anchors.position(i) - one.anchors.position(i)).norm(), 1e-6);
}

}  // namespace
}  // namespace rtls::calib
