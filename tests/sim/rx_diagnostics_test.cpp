// The DW1000-like diagnostics: the raw registers reproduce the power levels through eqs. 5.1/5.2, and
// the power difference separates LOS (≈ 4 dB) from a body-blocked path (≈ 11 dB).
#include "rtls/sim/rx_diagnostics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace rtls::sim {
namespace {

TEST(RxDiagnostics, RegistersReproduceThePowerLevels) {
  std::mt19937_64 rng(4);
  Link link;
  link.distance = 5.36;
  const RxDiagnostics d = rx_diagnostics(1.5, "T", "A0", link, rng);
  const double n = d.rxpacc;
  const double f2 = d.fp_ampl1 * d.fp_ampl1 + d.fp_ampl2 * d.fp_ampl2 + d.fp_ampl3 * d.fp_ampl3;
  EXPECT_NEAR(10.0 * std::log10(f2 / (n * n)) - kDw1000PowerConstant64, d.fp_power, 1e-9);
  EXPECT_NEAR(10.0 * std::log10(d.cir_power * 131072.0 / (n * n)) - kDw1000PowerConstant64, d.rx_power, 1e-9);
  EXPECT_NEAR(d.rx_power, kPowerAt1m - 20.0 * std::log10(5.36), 1e-12);
  EXPECT_EQ(d.los, 1);
  EXPECT_EQ(d.anchor, "A0");
}

TEST(RxDiagnostics, PowerDifferenceSeparatesLosFromBodyBlocking) {
  std::mt19937_64 rng(5);
  Link los, nlos;
  los.distance = nlos.distance = 8.0;
  nlos.los = false;
  nlos.attenuation_db = 10.0;  // the human material
  nlos.excess = 0.4;
  double s_los = 0, s_nlos = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const auto a = rx_diagnostics(0, "T", "A", los, rng), b = rx_diagnostics(0, "T", "A", nlos, rng);
    s_los += a.rx_power - a.fp_power;
    s_nlos += b.rx_power - b.fp_power;
    ASSERT_GE(a.rx_power, a.fp_power);
  }
  EXPECT_NEAR(s_los / n, 4.12, 0.1);         // dissertation LOS: 4.12 ± 1.13 dB
  EXPECT_NEAR(s_nlos / n, 4.12 + 7.0, 0.1);  // + (1 − κ)·A = 7 dB → ≈ 11 dB (NLOS 10.75 ± 5.51)
  EXPECT_LT(rx_power_dbm(nlos), rx_power_dbm(los));
}

}  // namespace
}  // namespace rtls::sim
