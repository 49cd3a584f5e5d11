// The public Bielefeld scenario-II table (../shared/data/bielefeld-nlos): our features reproduce its
// derived columns, and the power-threshold rule scores what nlos-identification.md §2.4 computed.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rtls/io/channel_table_io.hpp"
#include "rtls/nlos/cross_validation.hpp"
#include "rtls/nlos/features.hpp"
#include "rtls/nlos/metrics.hpp"
#include "rtls/nlos/power_threshold.hpp"
#include "support/test_support.hpp"

namespace rtls::nlos {
namespace {

std::filesystem::path table() {
  const auto data = rtls::test::shared_data();
  return data.empty() ? data : data / "bielefeld-nlos" / "uwbTestDataSetDiffScenarios_balanced.csv";
}

TEST(BielefeldNlosTable, OurLevelsAreTheTablesSwappedColumns) {
  const auto path = table();
  if (path.empty()) GTEST_SKIP() << "shared data not found";
  io::Diagnostics diag;
  const auto rows = io::read_channel_table(path, diag);
  ASSERT_EQ(rows.size(), 36015u);
  EXPECT_EQ(diag.errors(), 0);
  // The file's own RSS_CIR, RSS_FP, powerDiff (columns 10–12), read as plain text.
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  double worst = 0.0;
  for (const auto& r : rows) {
    ASSERT_TRUE(std::getline(in, line));
    std::stringstream ss(line);
    std::string field;
    std::vector<double> f;
    while (std::getline(ss, field, ',')) f.push_back(std::stod(field));
    ASSERT_EQ(f.size(), 13u);
    const PowerLevels l = power_levels(r.reading);
    worst = std::max({worst, std::abs(l.fp - f[9]), std::abs(l.rx - f[10]), std::abs(l.diff() - f[11])});
    ASSERT_TRUE(r.label.has_value());
    EXPECT_EQ(static_cast<int>(*r.label) + 1, static_cast<int>(f[12]));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(BielefeldNlosTable, PowerThresholdRuleScores) {
  const auto path = table();
  if (path.empty()) GTEST_SKIP() << "shared data not found";
  io::Diagnostics diag;
  const auto rows = io::read_channel_table(path, diag);
  const PowerThreshold rule;
  Confusion binary(2), three;
  for (const auto& r : rows) {
    const double d = power_levels(r.reading).diff();
    if (*r.label != ChannelClass::kMp) binary.add(*r.label, classify_binary(rule, d));
    three.add(*r.label, classify_three(rule, d));
  }
  EXPECT_EQ(binary.total(), 24010);
  EXPECT_NEAR(binary.accuracy(), 0.8425, 5e-5);
  EXPECT_NEAR(three.accuracy(), 0.5470, 5e-5);
  const int64_t expected[3][3] = {{11159, 6, 840}, {2936, 5463, 3606}, {8140, 788, 3077}};
  for (int t = 0; t < 3; ++t)
    for (int p = 0; p < 3; ++p)
      EXPECT_EQ(three.at(static_cast<ChannelClass>(t), static_cast<ChannelClass>(p)), expected[t][p])
          << t << p;
}

}  // namespace
}  // namespace rtls::nlos

namespace rtls::nlos {
namespace {

// Five-fold cross-validation of the default boosted trees on the public table, both fold schemes.
// Measured 0.9054 (stratified) and 0.9043 (blocks) with 12 features; scikit-learn's best on the
// same stratified folds is 0.9052 (docs/nlos.md). The margin allows another XGBoost release.
TEST(BielefeldNlosTable, BoostedTreesCrossValidated) {
  const auto path = table();
  if (path.empty()) GTEST_SKIP() << "shared data not found";
  io::Diagnostics diag;
  const auto rows = io::read_channel_table(path, diag);
  std::vector<ChannelReading> readings;
  std::vector<ChannelClass> labels;
  for (const auto& r : rows) {
    readings.push_back(r.reading);
    labels.push_back(*r.label);
  }
  const LabelledSet set = make_set(readings, labels, all_features(), 3);
  ASSERT_EQ(set.rows(), 36015u);
  for (FoldScheme scheme : {FoldScheme::kStratified, FoldScheme::kBlocks}) {
    const auto folds = assign_folds(set.y, 5, scheme, 1);
    const CrossValidation cv = cross_validate(ModelKind::kXgboost, set, folds);
    EXPECT_GT(cv.confusion.accuracy(), 0.895) << static_cast<int>(scheme);
    EXPECT_GT(cv.confusion.macro_f1(), 0.895);
    EXPECT_GT(cv.macro_auc, 0.97);
    // The cell that hurts mitigation: true NLOS called LOS.
    EXPECT_LT(cv.confusion.at(ChannelClass::kNlos, ChannelClass::kLos), 12005 / 15);
    EXPECT_EQ(cv.fold_accuracy.size(), 5u);
  }
}

}  // namespace
}  // namespace rtls::nlos
