// DOP in closed form: textbook anchor layouts around the point, the pseudorange (clock) model, the
// TDOA ↔ unknown-emission-time equivalence and the AoA scaling with distance.
#include "rtls/quality/dop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rtls/core/constants.hpp"
#include "rtls/quality/measurement_set.hpp"

namespace rtls::quality {
namespace {

const Vec3 kP(1.0, -2.0, 0.5);

/// Anchors at p ± r·e_x, ± r·e_y, ± r·e_z: GᵀG = Σ u uᵀ = 2I.
AnchorSet octahedron(double r) {
  std::vector<Anchor> a;
  for (int k = 0; k < 3; ++k)
    for (double s : {1.0, -1.0}) a.push_back({std::to_string(a.size()), kP + s * r * Vec3::Unit(k), 0});
  return AnchorSet(std::move(a));
}

/// Regular tetrahedron around p: Σ u = 0 and Σ u uᵀ = (4/3)·I.
AnchorSet tetrahedron(double r) {
  const Vec3 dirs[] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  std::vector<Anchor> a;
  for (const Vec3& d : dirs) a.push_back({std::to_string(a.size()), kP + r * d.normalized(), 0});
  return AnchorSet(std::move(a));
}

TEST(Dop, ToaOctahedronClosedForm) {
  // (GᵀG)⁻¹ = I/2: PDOP = sqrt(3/2), HDOP = 1, VDOP = sqrt(1/2); no clock → GDOP = PDOP, TDOP NaN.
  for (double r : {1.0, 7.5}) {  // ranges: independent of the distance
    const AnchorSet anchors = octahedron(r);
    const Dop d = dop(anchors, toa_set(anchors, 0.3).view(), kP);  // the set's σ is ignored
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(d.pdop, std::sqrt(1.5), 1e-12);
    EXPECT_NEAR(d.hdop, 1.0, 1e-12);
    EXPECT_NEAR(d.vdop, std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(d.gdop, d.pdop, 1e-15);
    EXPECT_TRUE(std::isnan(d.tdop));
  }
}

TEST(Dop, PseudorangeOctahedronHasAClockTerm) {
  // H = [u 1]: HᵀH = diag(2, 2, 2, 6) → TDOP = 1/sqrt(6), GDOP = sqrt(3/2 + 1/6) = sqrt(5/3).
  const AnchorSet anchors = octahedron(3.0);
  const Dop d = pseudorange_dop(anchors, toa_set(anchors, 1.0).view(), kP);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.pdop, std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(d.tdop, 1.0 / std::sqrt(6.0), 1e-12);
  EXPECT_NEAR(d.gdop, std::sqrt(5.0 / 3.0), 1e-12);
  // 2D (x, y, b): diag(2, 2, 6) → PDOP = HDOP = 1, VDOP = 0.
  const Dop d2 = pseudorange_dop(anchors, toa_set(anchors, 1.0).view(), kP, 2);
  ASSERT_TRUE(d2.ok());
  EXPECT_NEAR(d2.pdop, 1.0, 1e-12);
  EXPECT_NEAR(d2.hdop, 1.0, 1e-12);
  EXPECT_EQ(d2.vdop, 0.0);
  EXPECT_NEAR(d2.gdop, std::sqrt(1.0 + 1.0 / 6.0), 1e-12);
}

TEST(Dop, TetrahedronToaTdoaAndPseudorange) {
  // Σ u uᵀ = 4/3·I and ū = 0: TOA PDOP = sqrt(3·3/4) = 1.5; the centred TDOA form is the same matrix
  // (σ = 1 per arrival), so TDOA PDOP = 1.5 too; pseudorange TDOP = 1/2, GDOP = sqrt(2.25 + 0.25).
  const AnchorSet anchors = tetrahedron(2.0);
  const Dop toa = dop(anchors, toa_set(anchors, 1.0).view(), kP);
  const Dop tdoa = dop(anchors, tdoa_set_common_reference(anchors, 3, 0.1).view(), kP);
  const Dop pr = pseudorange_dop(anchors, toa_set(anchors, 1.0).view(), kP);
  ASSERT_TRUE(toa.ok() && tdoa.ok() && pr.ok());
  EXPECT_NEAR(toa.pdop, 1.5, 1e-12);
  EXPECT_NEAR(toa.hdop, std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(toa.vdop, std::sqrt(0.75), 1e-12);
  EXPECT_NEAR(tdoa.pdop, 1.5, 1e-12);
  EXPECT_NEAR(tdoa.gdop, tdoa.pdop, 1e-15);
  EXPECT_NEAR(pr.pdop, 1.5, 1e-12);
  EXPECT_NEAR(pr.tdop, 0.5, 1e-12);
  EXPECT_NEAR(pr.gdop, std::sqrt(2.5), 1e-12);
}

TEST(Dop, TdoaPdopEqualsPseudorangePdopAnywhere) {
  // Differencing removes the emission time exactly: the Schur complement of the clock in HᵀH is the
  // centred form Σ(u − ū)(u − ū)ᵀ.
  std::vector<Anchor> room;
  for (int k = 0; k < 8; ++k)
    room.push_back({std::to_string(k), {(k & 1) ? 10.0 : 0.0, (k & 2) ? 8.0 : 0.0, (k & 4) ? 3.0 : 0.0}, 0});
  const AnchorSet anchors(std::move(room));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.2, 0.8);
  for (int i = 0; i < 20; ++i) {
    const Vec3 p(10 * u(rng), 8 * u(rng), 3 * u(rng));
    for (int dims : {3, 2}) {
      const Dop tdoa = dop(anchors, tdoa_set_common_reference(anchors, i % 8, 1.0).view(), p, dims);
      const Dop pr = pseudorange_dop(anchors, toa_set(anchors, 1.0).view(), p, dims);
      ASSERT_TRUE(tdoa.ok() && pr.ok());
      EXPECT_NEAR(tdoa.pdop, pr.pdop, 1e-10 * pr.pdop);
      EXPECT_NEAR(tdoa.hdop, pr.hdop, 1e-10 * pr.hdop);
      EXPECT_NEAR(tdoa.vdop, pr.vdop, 1e-10 * pr.pdop);
      EXPECT_GT(pr.gdop, pr.pdop);
    }
  }
}

TEST(Dop, DopTimesSigmaIsTheCrlb) {
  const AnchorSet anchors = tetrahedron(4.0);
  const Vec3 p = kP + Vec3(0.3, -0.2, 0.1);
  for (double s : {0.01, 0.2}) {
    EXPECT_NEAR(crlb(anchors, toa_set(anchors, s).view(), p, NoiseModel{}).rms,
                s * dop(anchors, toa_set(anchors, 1.0).view(), p).pdop, 1e-12);
    EXPECT_NEAR(crlb(anchors, tdoa_set_common_reference(anchors, 0, s).view(), p, NoiseModel{}).rms,
                s * dop(anchors, tdoa_set_common_reference(anchors, 0, 1.0).view(), p).pdop, 1e-12);
  }
}

TEST(Dop, AoaIsMetresPerRadianAndGrowsWithDistance) {
  // Four sensors at the point's height, at distance ρ along ±x and ±y. A horizontal sensor on the x
  // axis informs y (azimuth, 1/ρ) and z (elevation, 1/ρ): F = (2 e_x e_xᵀ + 2 e_y e_yᵀ + 4 e_z e_zᵀ)/ρ²,
  // so PDOP = ρ·sqrt(1/2 + 1/2 + 1/4) = ρ·√5/2, HDOP = ρ, VDOP = ρ/2 (m per rad).
  for (double rho : {1.0, 2.5, 10.0}) {
    std::vector<Anchor> s;
    for (int k = 0; k < 2; ++k)
      for (double sign : {1.0, -1.0})
        s.push_back({std::to_string(s.size()), kP + sign * rho * Vec3::Unit(k), 0});
    const AnchorSet sensors(std::move(s));
    const Dop d = dop(sensors, aoa_set(sensors, deg2rad(1.0)).view(), kP);
    ASSERT_TRUE(d.ok());
    EXPECT_NEAR(d.pdop, rho * std::sqrt(5.0) / 2.0, 1e-12 * rho);
    EXPECT_NEAR(d.hdop, rho, 1e-12 * rho);
    EXPECT_NEAR(d.vdop, rho / 2.0, 1e-12 * rho);
    // angle_sigma scales the AoA DOP linearly.
    const Dop d2 = dop(sensors, aoa_set(sensors, 1.0).view(), kP, 3, {.angle_sigma = deg2rad(1.0)});
    EXPECT_NEAR(d2.pdop, deg2rad(1.0) * d.pdop, 1e-12 * rho);
  }
}

TEST(Dop, HybridDopIsTheBoundForUnitDistanceNoiseAndTheGivenAngleRatio) {
  const AnchorSet anchors = tetrahedron(3.0);
  MeasurementSet set = tdoa_set_common_reference(anchors, 0, 0.1);
  set.append(aoa_set(anchors, deg2rad(1.0)));
  const double ratio = deg2rad(1.0) / 0.1;  // σ_angle / σ_arrival, rad per m
  const Dop d = dop(anchors, set.view(), kP + Vec3(0.2, 0.1, -0.3), 3, {.angle_sigma = ratio});
  const Crlb b = crlb(anchors, set.view(), kP + Vec3(0.2, 0.1, -0.3), NoiseModel{});
  ASSERT_TRUE(d.ok() && b.ok());
  EXPECT_NEAR(d.pdop * 0.1, b.rms, 1e-12);
  // Adding angles to TDOA can only shrink the bound.
  EXPECT_LT(d.pdop,
            dop(anchors, tdoa_set_common_reference(anchors, 0, 0.1).view(), kP + Vec3(0.2, 0.1, -0.3)).pdop);
}

}  // namespace
}  // namespace rtls::quality
