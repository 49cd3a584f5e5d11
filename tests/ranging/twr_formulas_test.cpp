// The four TWR formulas and the TEEM / clock-drift error model against the reference values of
// ranging-twr.md §17 (R1–R16) and Appendix A.
#include <gtest/gtest.h>

#include <random>

#include "rtls/core/constants.hpp"
#include "rtls/ranging/twr_error.hpp"
#include "rtls/ranging/twr_intervals.hpp"
#include "twr_test_units.hpp"

namespace rtls::ranging {
namespace {

using namespace twr_test;  // NOLINT(google-build-using-namespace): kPpm, kUs, ..., kAll

TEST(TwrFormulas, EveryMethodIsExactWithoutErrorsForAnyReplyTimes) {  // R1
  for (const TwrMethod m : kAll)
    for (const double tof : {0.0, 10 * kNs, 333 * kNs})
      for (const auto& [ta, tb] :
           {std::pair{490 * kUs, 490 * kUs}, {4640 * kUs, 400 * kUs}, {1 * kUs, 2200 * kUs}})
        EXPECT_NEAR(time_of_flight(m, true_intervals(m, tof, ta, tb)), tof, 1e-17) << twr_method_name(m);
}

TEST(TwrFormulas, MethodNamesRoundTrip) {
  for (const TwrMethod m : kAll) EXPECT_EQ(parse_twr_method(twr_method_name(m)), m);
  EXPECT_FALSE(parse_twr_method("ds").has_value());
}

TEST(TwrErrorModel, TypeIAllMethodsGiveHalfXiTimesReply) {  // R2, R13
  const TwrErrorModel e{0, 0, 1 * kPpm, 1 * kPpm, 490 * kUs};
  for (const TwrMethod m : kAll) {
    EXPECT_NEAR(tof_error_exact(m, 0.0, 490 * kUs, 490 * kUs, e), 0.2450 * kNs, 0.0001 * kNs)
        << twr_method_name(m);
    EXPECT_NEAR(tof_error_closed_form(m, 0.0, 490 * kUs, 490 * kUs, e), 0.2450 * kNs, 0.0001 * kNs);
  }
  const TwrErrorModel e2{0, 0, 2 * kPpm, 2 * kPpm, 0};
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, 0.0, 1000 * kUs, 1000 * kUs, e2), 1000.000 * kPs,
              0.001 * kPs);
}

TEST(TwrErrorModel, AltDsIsIndependentOfDriftWhileSdsSsAdsAreNot) {  // R3, R15
  const TwrErrorModel e{20 * kPpm, -20 * kPpm, 0, 0, 400 * kUs};
  const double tof = 5.494 / kSpeedOfLightVacuum;  // ≈ 18.33 ns
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, tof, 4640 * kUs, 400 * kUs, e), 0.0, 0.001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 4640 * kUs, 400 * kUs, e), -42.40 * kNs, 0.01 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSs, tof, 4640 * kUs, 400 * kUs, e), 8.00 * kNs, 0.01 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAds, tof, 4640 * kUs, 400 * kUs, e), 4.00 * kNs, 0.01 * kNs);
  // R15: SDS keeps ¼(e_A − e_B)(t_B − t_A) = ¼·20 ppm·(−439 µs) ≈ −2.2 ns.
  const TwrErrorModel e15{10 * kPpm, -10 * kPpm, 0, 0, 0};
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, 0.0, 839 * kUs, 400 * kUs, e15), -2.195 * kNs, 0.001 * kNs);
  // AltDS exact drift-only form: T·2(1+e_A)(1+e_B)/(2+e_A+e_B) − T.
  const double ea = 20 * kPpm, eb = 7 * kPpm;
  const double exact = tof * 2 * (1 + ea) * (1 + eb) / (2 + ea + eb) - tof;
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, tof, 1640 * kUs, 400 * kUs, {ea, eb, 0, 0, 0}), exact,
              1e-18);
}

TEST(TwrErrorModel, TypeIISymmetricRepliesSdsEqualsAltDs) {  // R4, R5
  const TwrErrorModel e{10 * kPpm, -10 * kPpm, 1 * kPpm, 1 * kPpm, 490 * kUs};
  const double tof = 10 * kNs;
  const double sds = tof_error_exact(TwrMethod::kSds, tof, 490 * kUs, 490 * kUs, e);
  const double alt = tof_error_exact(TwrMethod::kAltDs, tof, 490 * kUs, 490 * kUs, e);
  EXPECT_NEAR(sds, 0.2450 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(alt, sds, 1e-3 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSs, tof, 490 * kUs, 490 * kUs, e), 5.1451 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAds, tof, 490 * kUs, 490 * kUs, e), 2.6950 * kNs, 0.0001 * kNs);
  const TwrErrorModel e0{10 * kPpm, -10 * kPpm, 0, 0, 0};
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSs, tof, 490 * kUs, 490 * kUs, e0), 4.9001 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAds, tof, 490 * kUs, 490 * kUs, e0), 2.4500 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 490 * kUs, 490 * kUs, e0), 0.0, 0.0001 * kNs);
}

TEST(TwrErrorModel, SsErrorGrowsLinearlyWithItsReplyTime) {  // R7
  const TwrErrorModel e{1 * kPpm, 0, 0, 0, 0};
  for (const double tb : {100 * kUs, 1000 * kUs, 3000 * kUs})  // ½·1 ppm per unit of reply: 0.5 ns per ms
    EXPECT_NEAR(tof_error_exact(TwrMethod::kSs, 0.0, 0.0, tb, e), 0.5 * kNs * (tb / 1e-3), 1e-6 * kNs);
}

TEST(TwrErrorModel, SdsGrowsWithReplyAsymmetryAndAltDsDoesNot) {  // R8, R9, R10
  const TwrErrorModel e{10 * kPpm, -10 * kPpm, 1 * kPpm, 1 * kPpm, 0};
  const double tof = 10 * kNs;
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 840 * kUs, 400 * kUs, e), -1.8900 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 400 * kUs, 840 * kUs, e), 2.5100 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 1640 * kUs, 400 * kUs, e), -5.6900 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kSds, tof, 840 * kUs, 400 * kUs, {10 * kPpm, -10 * kPpm, 0, 0, 0}),
              -2.2000 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, tof, 840 * kUs, 400 * kUs, e), 0.2710 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, tof, 400 * kUs, 840 * kUs, e), 0.2710 * kNs, 0.0001 * kNs);
  EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, tof, 1640 * kUs, 400 * kUs, e), 0.3216 * kNs, 0.0001 * kNs);
  // Fig. 3.8(b) ordering, 400/840 µs: SS > ADS > SDS > AltDS.
  const double ss = tof_error_exact(TwrMethod::kSs, tof, 400 * kUs, 840 * kUs, e);
  const double ads =
      tof_error_exact(TwrMethod::kAds, tof, 400 * kUs, 840 * kUs, {10e-6, -10e-6, 1e-6, 1e-6, 840e-6});
  EXPECT_NEAR(ss, 8.82 * kNs, 0.01 * kNs);
  EXPECT_NEAR(ads, 4.62 * kNs, 0.01 * kNs);
}

TEST(TwrErrorModel, AppendixAAltDsNumbers) {
  struct Row {
    double tof, ta, tb, ea, eb, xa, xb, exact_ps, approx_ps;
  };
  const Row rows[] = {
      {0, 490, 490, 0, 0, 1, 1, 245.000, 245.000},
      {0, 490, 490, 10, -10, 2, 1, 367.499, 367.499},
      {0, 1640, 400, 10, -10, 1, 1, 321.569, 321.569},
      {33.356 * kNs, 1640, 400, 20, -20, 3, 0.5, 562.819, 562.737},
      {0, 1000, 1000, 0, 0, 2, 2, 1000.000, 1000.000},
  };
  for (const Row& r : rows) {
    const TwrErrorModel e{r.ea * kPpm, r.eb * kPpm, r.xa * kPpm, r.xb * kPpm, 0};
    EXPECT_NEAR(tof_error_exact(TwrMethod::kAltDs, r.tof, r.ta * kUs, r.tb * kUs, e), r.exact_ps * kPs,
                0.002 * kPs);
    // (3.20) alone (without the T-proportional drift term) is the Type III approximation of the table.
    const double drift_term = 0.5 * r.tof * (e.e_a + e.e_b);
    EXPECT_NEAR(tof_error_closed_form(TwrMethod::kAltDs, r.tof, r.ta * kUs, r.tb * kUs, e) - drift_term,
                r.approx_ps * kPs, 0.002 * kPs);
  }
}

TEST(TwrErrorModel, ClosedFormsAgreeWithExactEvaluationOverTheTable32Grid) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> drift(-20 * kPpm, 20 * kPpm), xi(0, 5 * kPpm), ta(0, 2200 * kUs),
      tb(0, 1000 * kUs);
  for (int i = 0; i < 2000; ++i) {
    const double x = xi(rng);
    const TwrErrorModel e{drift(rng), drift(rng), x, x, 0};
    const double a = ta(rng), b = tb(rng);
    for (const TwrMethod m : kAll) {
      TwrErrorModel em = e;
      if (m == TwrMethod::kAds) em.t_ack = b;
      EXPECT_NEAR(tof_error_closed_form(m, 10 * kNs, a, b, em), tof_error_exact(m, 10 * kNs, a, b, em),
                  1e-4 * kNs)
          << twr_method_name(m) << " " << a << " " << b;
    }
  }
}

}  // namespace
}  // namespace rtls::ranging
