#include "rtls/calib/fire_rescue_procedure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rtls/calib/anchor_calibration.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/sim/fire_rescue.hpp"

namespace rtls::calib {
namespace {

TEST(FireRescueProcedure, ExactConstructionOnThePaperSite) {
  const sim::FireRescueSite site = sim::fire_rescue_site();
  const Vec3 a1 = site.anchors.position(*site.anchors.find("1"));
  const Vec3 a2 = site.anchors.position(*site.anchors.find("2"));
  const Vec3 a4 = site.anchors.position(*site.anchors.find("4"));
  FireRescueInputs in{a1.z(), a2.z(), (a1 - a2).norm(), (a1 - a4).norm(), (a2 - a4).norm()};
  const FireRescueResult r = fire_rescue_procedure(in);
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0]);
  for (const Anchor& a : site.anchors.all())
    EXPECT_LT((r.anchors.position(*r.anchors.find(a.id)) - a.position).norm(), 1e-12) << a.id;
  ASSERT_TRUE(r.angle_deg.has_value());
  EXPECT_NEAR(*r.angle_deg, 90.0, 1e-9);
  // TC-15 sensitivities: ∂y2/∂d12 = d12/y2 = 1.16 for the assumed 4 m square.
  FireRescueInputs bumped = in;
  bumped.d12 += 1e-6;
  EXPECT_NEAR((fire_rescue_procedure(bumped).y2 - r.y2) / 1e-6, 1.16, 0.005);
}

TEST(FireRescueProcedure, BadInputGetsClearMessages) {
  const auto first_error = [](const FireRescueInputs& in) {
    const FireRescueResult r = fire_rescue_procedure(in);
    EXPECT_FALSE(r.ok);
    return r.errors.empty() ? std::string() : r.errors.front();
  };
  EXPECT_NE(first_error({2.85, 0.5, -4.6, 4.6, {}}).find("d12 = -4.6 m is negative"), std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 4.6, kNaN, {}}).find("d14 = nan is not a finite number"),
            std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 2.0, 4.6, {}}).find("d12 = 2 m is impossible"), std::string::npos);
  EXPECT_NE(first_error({0.4, 0.5, 4.6, 4.6, {}}).find("not above h0"), std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 4.639, 4.639, 9.5}).find("triangle inequality"), std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 4.639, 4.639, 8.5}).find("triangle inequality with the ground"),
            std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 4.639, 4.639, 6.2}).find("not 90°"), std::string::npos);
  EXPECT_NE(first_error({2.85, 0.5, 4.639, 4.639, 0.0}).find("d24 = 0 m"), std::string::npos);
}

// One blocked (NLOS, +0.3 m) range of the square 4 m site: the check says which range can be the long one.
TEST(FireRescueProcedure, OneBlockedRangeIsNamedBySign) {
  const double h = 2.85, h0 = 0.5, side = 4.0;
  const double d12 = std::hypot(side, h - h0), d24 = side * std::sqrt(2.0);
  const FireRescueResult long24 = fire_rescue_procedure({h, h0, d12, d12, d24 + 0.3});
  ASSERT_FALSE(long24.ok);
  EXPECT_NE(long24.errors.front().find("d24 reads 0.300 m long"), std::string::npos) << long24.errors.front();
  const FireRescueResult long14 = fire_rescue_procedure({h, h0, d12, d12 + 0.3, d24});
  ASSERT_FALSE(long14.ok);
  EXPECT_NE(long14.errors.front().find("d12 or d14 reads long"), std::string::npos) << long14.errors.front();
  // Unchecked without d24: the paper's procedure alone cannot see it.
  EXPECT_TRUE(fire_rescue_procedure({h, h0, d12, d12 + 0.3, std::nullopt}).ok);
}

// Table 2/3 of the paper, simulated. Error sources of the 4-anchor procedure (docs/calibration.md):
// one UWB range per pair with σ_r, the air-anchor height known to σ_h, bracket heights off by σ_b,
// the right angle off by σ_ε, anchor 3 placed at the corner to σ_3 (horizontal).
struct FireRescueNoise {
  double sigma_r = 0.06, sigma_h = 0.05, sigma_b = 0.01, sigma_eps_deg = 2.0, sigma_3 = 0.10;
};

struct Mc {
  double mrse_procedure = 0, mrse_nanchor = 0, max_procedure = 0, min_procedure = 1e9;
  Vec3 abs_err[4] = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
};

Mc run_fire_rescue_mc(int runs, uint64_t seed, const FireRescueNoise& nz = {}) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Mc mc;
  const double h = 2.85, h0 = 0.5, side = 4.0;
  for (int k = 0; k < runs; ++k) {
    const double eps = deg2rad(nz.sigma_eps_deg) * g(rng);
    // Truth in the frame of the paper: origin under anchor 1, +X through anchor 4.
    Vec3 t[4] = {Vec3(0, 0, h), Vec3(-side * std::sin(eps), side * std::cos(eps), h0 + nz.sigma_b * g(rng)),
                 Vec3(side + nz.sigma_3 * g(rng), side + nz.sigma_3 * g(rng), h0 + nz.sigma_b * g(rng)),
                 Vec3(side, 0, h0 + nz.sigma_b * g(rng))};
    const double h_known = h + nz.sigma_h * g(rng);
    auto meas = [&](int i, int j) { return (t[i] - t[j]).norm() + nz.sigma_r * g(rng); };
    const double d12 = meas(0, 1), d14 = meas(0, 3), d13 = meas(0, 2), d23 = meas(1, 2), d24 = meas(1, 3),
                 d34 = meas(2, 3);
    const FireRescueResult p = fire_rescue_procedure({h_known, h0, d12, d14, std::nullopt});
    EXPECT_TRUE(p.ok);
    if (!p.ok) continue;
    double mp = 0;
    for (int i = 0; i < 4; ++i) {
      const Vec3 e = p.anchors.position(i) - t[i];
      mp += e.norm() / 4;
      mc.abs_err[i] += e.cwiseAbs() / runs;
    }
    mc.mrse_procedure += mp / runs;
    mc.max_procedure = std::max(mc.max_procedure, mp);
    mc.min_procedure = std::min(mc.min_procedure, mp);
    // The N-anchor method on the same kind of ranges, all six pairs, same known heights.
    CalibrationOptions o;
    o.origin = "1";
    o.x_axis = "4";
    o.plane = "2";
    o.priors = {{"1", kNaN, kNaN, h_known, nz.sigma_h},
                {"2", kNaN, kNaN, h0, 0.0},
                {"3", kNaN, kNaN, h0, 0.0},
                {"4", kNaN, kNaN, h0, 0.0}};
    const std::vector<InterAnchorRange> ranges = {
        {"1", "2", d12, nz.sigma_r, 0}, {"1", "4", d14, nz.sigma_r, 0}, {"1", "3", d13, nz.sigma_r, 0},
        {"2", "3", d23, nz.sigma_r, 0}, {"2", "4", d24, nz.sigma_r, 0}, {"3", "4", d34, nz.sigma_r, 0}};
    const CalibrationResult c = calibrate_anchors(ranges, o);
    EXPECT_TRUE(c.ok) << c.message;
    if (!c.ok) continue;
    double mn = 0;
    for (int i = 0; i < 4; ++i) mn += (c.find(std::to_string(i + 1))->position - t[i]).norm() / 4;
    mc.mrse_nanchor += mn / runs;
  }
  return mc;
}

TEST(FireRescueProcedure, ReproducesTable2And3Behaviour) {
  const Mc mc = run_fire_rescue_mc(200, 20230911);
  std::printf("MRSE procedure %.4f m (min %.4f, max %.4f), N-anchor %.4f m\n", mc.mrse_procedure,
              mc.min_procedure, mc.max_procedure, mc.mrse_nanchor);
  for (int i = 0; i < 4; ++i)
    std::printf("anchor %d mean |error| x %.3f y %.3f z %.3f\n", i + 1, mc.abs_err[i].x(), mc.abs_err[i].y(),
                mc.abs_err[i].z());
  // Paper: 0.097 m auto-positioning (0.068 m total station).
  EXPECT_GT(mc.mrse_procedure, 0.08);
  EXPECT_LT(mc.mrse_procedure, 0.12);
  EXPECT_LT(mc.mrse_nanchor, 0.8 * mc.mrse_procedure);
  // Table 3's pattern: anchor 1 errs only in z, anchor 4 only in x and z (on the axis by construction),
  // anchor 3 carries the errors of 2 and 4 plus its own placement.
  EXPECT_EQ(mc.abs_err[0].x(), 0.0);
  EXPECT_EQ(mc.abs_err[0].y(), 0.0);
  EXPECT_EQ(mc.abs_err[3].y(), 0.0);
  EXPECT_GT(mc.abs_err[2].x(), mc.abs_err[3].x());
  EXPECT_GT(mc.abs_err[2].y(), mc.abs_err[1].y());
}

// On a lab platform with exact placement (the paper's experiment) the procedure's assumptions are
// true, and they are worth more than the four extra ranges: the N-anchor method is then not better.
TEST(FireRescueProcedure, ExactPlacementFavoursTheProcedure) {
  const Mc mc = run_fire_rescue_mc(200, 20230912, {0.06, 0.05, 0.0, 0.0, 0.0});
  std::printf("exact placement: MRSE procedure %.4f m, N-anchor %.4f m\n", mc.mrse_procedure,
              mc.mrse_nanchor);
  EXPECT_LT(mc.mrse_procedure, mc.mrse_nanchor);
  EXPECT_LT(mc.mrse_procedure, 0.075);
}

}  // namespace
}  // namespace rtls::calib
