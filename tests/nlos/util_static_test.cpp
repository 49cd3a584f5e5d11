// The UTIL static identification tests (../shared/data/util-nlos): the importer against the
// folder README's own table, the labels from each test's condition, and the classifiers scored
// with every test held out in turn (docs/nlos.md, "UTIL static tests").
#include <gtest/gtest.h>

#include <map>

#include "rtls/io/util_static_io.hpp"
#include "rtls/nlos/cross_validation.hpp"
#include "support/test_support.hpp"

namespace rtls::nlos {
namespace {

const io::UtilStaticData* data() {
  static const io::UtilStaticData d = [] {
    const auto dir = rtls::test::shared_data() / "util-nlos";
    io::Diagnostics diag;
    if (rtls::test::shared_data().empty() || !std::filesystem::exists(dir)) return io::UtilStaticData{};
    return io::read_util_static(dir, diag);
  }();
  return d.tests.empty() ? nullptr : &d;
}

const io::UtilStaticTest& test_named(const io::UtilStaticData& d, const std::string& name) {
  for (const auto& t : d.tests)
    if (t.name == name) return t;
  throw std::runtime_error("no test " + name);
}

TEST(UtilStatic, TheImporterAgreesWithTheFolderReadme) {
  const auto* d = data();
  if (d == nullptr) GTEST_SKIP() << "shared data not found";
  ASSERT_EQ(d->tests.size(), 19u);
  // README: true tdoa12 and median error of tdoa12, m (3 decimals there).
  const std::map<std::string, std::pair<double, double>> readme{{"lineT1", {-3.411, -0.056}},
                                                                {"lineT12", {2.079, 0.079}},
                                                                {"angleT12", {-0.052, 0.090}},
                                                                {"metal-anTag-data1", {-0.166, -0.214}},
                                                                {"plastic-anTag-data1", {-0.167, -0.067}},
                                                                {"metal-anTag-data-mp", {-0.167, -3.943}}};
  for (const auto& [name, v] : readme) {
    const auto& t = test_named(*d, name);
    EXPECT_NEAR(t.true_tdoa12, v.first, 6e-4) << name;
    EXPECT_NEAR(t.median_error, v.second, 6e-4) << name;
  }
  EXPECT_EQ(test_named(*d, "metal-anTag-data1").condition, "anTag");
  EXPECT_EQ(test_named(*d, "metal-anTag-data1").material, "metal");
  EXPECT_EQ(test_named(*d, "wooden-shelf-anAn-data1").material, "wooden-shelf");
  EXPECT_EQ(test_named(*d, "los-data").condition, "los");
  // Labels: only anchor 1 → tag in an anTag test is NLOS; the tag's links only, by default.
  std::map<std::string, int> nlos_links;
  for (const auto& l : d->links) {
    ASSERT_TRUE(l.link == "an1-tag" || l.link == "an2-tag") << l.link;
    EXPECT_TRUE(std::isfinite(l.row.reading.snr) && l.row.reading.snr > 0.0);
    EXPECT_TRUE(std::isfinite(l.row.reading.power_dif));
    const auto& t = d->tests[static_cast<size_t>(l.test)];
    const bool nlos = t.condition == "anTag" && l.link == "an1-tag";
    EXPECT_EQ(*l.row.label, nlos ? ChannelClass::kNlos : ChannelClass::kLos) << t.name << " " << l.link;
    if (nlos) ++nlos_links[t.name];
  }
  EXPECT_EQ(nlos_links.size(), 7u);  // six materials and the fully blocked metal trial
  EXPECT_EQ(nlos_links["metal-anTag-data1"], 2698);
}

TEST(UtilStatic, TagSideQualityDoesNotCarryToAnUnseenTest) {
  // Leave one test out: SNR and power difference of the tag's links identify the blocked link of a
  // test never trained on hardly better than chance, and the fully blocked metal trial, whose
  // signal looks better than the partly blocked one, is called LOS. The figures of docs/nlos.md,
  // asserted with a margin; a classifier that learned the tests instead of the channel would score
  // far higher on shuffled folds (checked too).
  const auto* d = data();
  if (d == nullptr) GTEST_SKIP() << "shared data not found";
  std::vector<ChannelReading> readings;
  std::vector<ChannelClass> labels;
  std::vector<int> folds;
  for (const auto& l : d->links) {
    readings.push_back(l.row.reading);
    labels.push_back(*l.row.label);
    folds.push_back(l.test);
  }
  const LabelledSet set = make_set(readings, labels, util_features(), 2);
  ASSERT_EQ(set.rows(), d->links.size());
  TrainOptions o;
  o.rounds = 30;
  const CrossValidation by_test = cross_validate(ModelKind::kXgboost, set, folds, o);
  EXPECT_GT(by_test.confusion.accuracy(), 0.70);
  EXPECT_LT(by_test.macro_auc, 0.75);
  size_t mp_nlos = 0, mp_rows = 0;
  int mp = -1;
  for (size_t i = 0; i < d->tests.size(); ++i)
    if (d->tests[i].name == "metal-anTag-data-mp") mp = static_cast<int>(i);
  for (size_t i = 0; i < set.rows(); ++i)
    if (folds[i] == mp && d->links[i].link == "an1-tag") {
      ++mp_rows;
      mp_nlos += most_probable(by_test.p[i], 2) == ChannelClass::kNlos;
    }
  ASSERT_GT(mp_rows, 2000u);
  EXPECT_LT(static_cast<double>(mp_nlos) / static_cast<double>(mp_rows), 0.2);  // called LOS
  const auto shuffled = assign_folds(set.y, 5, FoldScheme::kStratified, 1);
  EXPECT_GT(cross_validate(ModelKind::kXgboost, set, shuffled, o).macro_auc, by_test.macro_auc + 0.1);
}

}  // namespace
}  // namespace rtls::nlos
