#include "rtls/nlos/features.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rtls::nlos {
namespace {

// The first row of the Bielefeld balanced table (nlos-identification.md §3.2, worked example).
ChannelReading first_row() {
  ChannelReading r;
  r.dist = 5.36;
  r.fp_index = 47561;
  r.fp_ampl1 = 2229;
  r.fp_ampl2 = 2343;
  r.fp_ampl3 = 2238;
  r.cir_power = 321;
  r.std_noise = 8;
  r.max_noise = 230;
  r.rxpacc = 123;
  return r;
}

TEST(NlosFeatures, PowerLevelsOfTheWorkedExample) {
  const PowerLevels l = power_levels(first_row());
  EXPECT_NEAR(l.fp, -91.644116, 1e-6);
  EXPECT_NEAR(l.rx, -87.297953, 1e-6);
  EXPECT_NEAR(l.diff(), 4.346163, 1e-6);
  // With the 16 MHz constant both levels are 7.97 dB higher and the difference is the same.
  const PowerLevels l16 = power_levels(first_row(), *power_constant(16));
  EXPECT_NEAR(l16.fp, -83.674116, 1e-6);
  EXPECT_NEAR(l16.rx, -79.327953, 1e-6);
  EXPECT_NEAR(l16.diff(), l.diff(), 1e-12);
}

TEST(NlosFeatures, PowerConstantByPrfWithoutTheDissertationsTypo) {
  EXPECT_DOUBLE_EQ(*power_constant(16), 113.77);
  EXPECT_DOUBLE_EQ(*power_constant(64), 121.74);
  EXPECT_FALSE(power_constant(32).has_value());
  EXPECT_DOUBLE_EQ(kDatasetPowerConstant, 121.74);
  EXPECT_NE(*power_constant(16), 133.77);
}

TEST(NlosFeatures, ExtractsTheTwelveInTableOrder) {
  const FeatureList all = all_features();
  ASSERT_EQ(all.size(), static_cast<size_t>(kTableFeatureCount));
  std::array<double, kFeatureCount> v{};
  ASSERT_FALSE(extract_features(first_row(), all, v).has_value());
  const std::array<double, 9> registers{5.36, 47561, 2229, 2343, 2238, 321, 8, 230, 123};
  for (size_t i = 0; i < registers.size(); ++i) EXPECT_EQ(v[i], registers[i]) << column_name(all[i]);
  EXPECT_NEAR(v[9], -91.644116, 1e-6);
  EXPECT_NEAR(v[10], -87.297953, 1e-6);
  EXPECT_NEAR(v[11], 4.346163, 1e-6);
  std::array<double, 3> s{};
  ASSERT_FALSE(extract_features(first_row(), script_features(), s).has_value());
  EXPECT_EQ(s[0], 5.36);
  EXPECT_EQ(s[1], 2229);
  EXPECT_EQ(s[2], 321);
}

TEST(NlosFeatures, NamesBothWaysAndFeatureLists) {
  for (Feature f : all_features()) {
    EXPECT_EQ(feature_by_name(column_name(f)), f);
    EXPECT_EQ(feature_by_name(feature_name(f)), f);
  }
  EXPECT_EQ(column_name(Feature::kFpLevel), "RSS_CIR");  // the table's swapped names
  EXPECT_EQ(column_name(Feature::kRxLevel), "RSS_FP");
  EXPECT_EQ(parse_feature_list("Dist,FPAmp1,CIR"), script_features());
  EXPECT_EQ(parse_feature_list("all"), all_features());
  EXPECT_EQ(format_feature_list(parse_feature_list("power_diff,dist")), "power_diff,dist");
  EXPECT_THROW(parse_feature_list("dist,rssi"), std::invalid_argument);
  EXPECT_EQ(parse_feature_list("util"), (FeatureList{Feature::kSnr, Feature::kPowerDif}));
  EXPECT_EQ(parse_feature_list("snr,power_dif"), util_features());
  EXPECT_THROW(parse_feature_list("dist,Dist"), std::invalid_argument);
  EXPECT_THROW(parse_feature_list(""), std::invalid_argument);
  try {
    parse_feature_list("dist,bogus");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'bogus'"), std::string::npos) << e.what();
  }
}

TEST(NlosFeatures, RejectsMissingNonFiniteAndOutOfRangeReadingsNamingTheFeature) {
  std::array<double, kFeatureCount> v{};
  const FeatureList all = all_features();
  struct Case {
    void (*spoil)(ChannelReading&);
    Feature feature;
    const char* what;
  };
  const Case cases[] = {
      {[](ChannelReading& r) { r.fp_ampl2 = kNaN; }, Feature::kFpAmpl2, "is missing"},
      {[](ChannelReading& r) { r.cir_power = INFINITY; }, Feature::kCirPower, "is not finite"},
      {[](ChannelReading& r) { r.fp_ampl1 = -1; }, Feature::kFpAmpl1, "is out of range"},
      {[](ChannelReading& r) { r.rxpacc = 0; }, Feature::kRxpacc, "is out of range"},
      {[](ChannelReading& r) { r.dist = 0; }, Feature::kDist, "is out of range"},
      {[](ChannelReading& r) { r.max_noise = kNaN; }, Feature::kMaxNoise, "is missing"},
  };
  for (const Case& c : cases) {
    ChannelReading r = first_row();
    c.spoil(r);
    const auto bad = extract_features(r, all, v);
    ASSERT_TRUE(bad.has_value()) << describe({c.feature, c.what});
    EXPECT_EQ(bad->feature, c.feature) << describe(*bad);
    EXPECT_STREQ(bad->what, c.what) << describe(*bad);
  }
  // A level that cannot be formed names the register it needs, even if only the level is asked for.
  ChannelReading r = first_row();
  r.fp_ampl3 = kNaN;
  const auto bad = extract_features(r, {Feature::kPowerDiff}, v);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(describe(*bad), "feature fp_ampl3 is missing");
  // All amplitudes 0: no first-path power, so no level (out of range), not −inf passed on.
  r = first_row();
  r.fp_ampl1 = r.fp_ampl2 = r.fp_ampl3 = 0;
  const auto zero = extract_features(r, {Feature::kFpLevel}, v);
  ASSERT_TRUE(zero.has_value());
  EXPECT_EQ(describe(*zero), "feature fp_level is out of range");
  // The features not asked for do not matter.
  r = first_row();
  r.std_noise = kNaN;
  EXPECT_FALSE(extract_features(r, script_features(), v).has_value());
}

}  // namespace
}  // namespace rtls::nlos

namespace rtls::nlos {
namespace {

TEST(NlosFeatures, UtilFeaturesTakeAnySignedPowerDifferenceButAPositiveSnr) {
  ChannelReading r;
  r.snr = 22.3;
  r.power_dif = -15.3;  // seen in the UTIL logs: the radio's own difference can be negative
  std::array<double, 2> v{};
  ASSERT_FALSE(extract_features(r, util_features(), v).has_value());
  EXPECT_DOUBLE_EQ(v[0], 22.3);
  EXPECT_DOUBLE_EQ(v[1], -15.3);
  r.snr = 0.0;
  const auto bad = extract_features(r, util_features(), v);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(describe(*bad), "feature snr is out of range");
  r.snr = 5.0;
  r.power_dif = std::numeric_limits<double>::infinity();
  EXPECT_EQ(describe(*extract_features(r, util_features(), v)), "feature power_dif is not finite");
  EXPECT_EQ(describe(*extract_features(ChannelReading{}, util_features(), v)), "feature snr is missing");
}

}  // namespace
}  // namespace rtls::nlos
