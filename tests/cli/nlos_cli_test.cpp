// rtls nlos through the real binary: train → model file → eval → classify on a labelled table, and
// the errors a user meets (unknown feature, a model that does not fit, a table without labels).
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "cli/cli_support.hpp"

namespace rtls::test {
namespace {

// A small labelled table in the Bielefeld naming: LOS rows with a strong first path, NLOS with a
// weak one, MP in between (the per-class means of nlos-identification.md §3.4), seeded.
std::filesystem::path write_table(const std::filesystem::path& dir, bool labels) {
  const auto path = dir / (labels ? "train.csv" : "unlabelled.csv");
  std::ofstream out(path);
  out << "Dist,FP,FPAmp1,FPAmp2,FPAmp3,CIR,stdN,maxN,preamCnt" << (labels ? ",Label" : "") << "\n";
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z(0.0, 1.0);
  const double amp[3] = {2140, 833, 1710}, cir[3] = {309, 161, 252}, dist[3] = {4.3, 7.9, 13.0};
  for (int i = 0; i < 300; ++i) {
    const int c = i % 3;
    out << std::max(0.5, dist[c] + 1.5 * z(rng)) << ",47700," << std::max(50.0, amp[c] + 150 * z(rng)) << ","
        << std::max(50.0, amp[c] + 150 * z(rng)) << "," << std::max(50.0, amp[c] * 0.8 + 150 * z(rng)) << ","
        << std::max(20.0, cir[c] + 30 * z(rng)) << ",12,300,123";
    if (labels) out << "," << c + 1;
    out << "\n";
  }
  return path;
}

TEST(NlosCli, TrainEvalClassify) {
  const auto d = scratch_dir("nlos-cli-train");
  const auto data = write_table(d, true), model = d / "m.json";
  auto r = run_rtls("nlos train --data " + data.string() + " --model xgb --rounds 20 --out " + model.string(),
                    "nlos-train");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Into a file (not a terminal): whole lines, no carriage returns.
  EXPECT_NE(r.err.find("  training 100 %\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("  training 50 %\n"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  std::ifstream in(model);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["kind"], "xgb");
  EXPECT_EQ(j["features"].size(), 12u);
  EXPECT_NE(j["trained_on"].get<std::string>().find("300 rows"), std::string::npos);

  r = run_rtls("nlos eval --json --data " + data.string() + " --model " + model.string(), "nlos-eval");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto scores = nlohmann::json::parse(r.out);
  EXPECT_EQ(scores["rows"], 300);
  EXPECT_GT(scores["accuracy"].get<double>(), 0.9);  // resubstitution on well-separated classes
  EXPECT_EQ(scores["confusion"].size(), 3u);

  r = run_rtls("nlos eval --json --quiet --data " + data.string() + " --cv 3 --rounds 20 --write-folds " +
                   (d / "folds.csv").string(),
               "nlos-cv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto cv = nlohmann::json::parse(r.out);
  EXPECT_EQ(cv["fold_accuracy"].size(), 3u);
  EXPECT_GT(cv["accuracy"].get<double>(), 0.8);
  // The written folds read back give the same result.
  const auto again = run_rtls("nlos eval --json --quiet --data " + data.string() +
                                  " --cv 3 --rounds 20 --folds " + (d / "folds.csv").string(),
                              "nlos-cv-folds");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(nlohmann::json::parse(again.out)["accuracy"], cv["accuracy"]);

  const auto unlabelled = write_table(d, false);
  r = run_rtls("nlos classify --model " + model.string() + " --input " + unlabelled.string() + " --out " +
                   (d / "classes.csv").string(),
               "nlos-classify");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream classes(d / "classes.csv");
  std::string header, line;
  std::getline(classes, header);
  EXPECT_NE(header.find(",class,p_LOS,p_NLOS,p_MP"), std::string::npos) << header;
  int rows = 0;
  while (std::getline(classes, line)) ++rows;
  EXPECT_EQ(rows, 300);
}

TEST(NlosCli, ClearErrors) {
  const auto d = scratch_dir("nlos-cli-errors");
  const auto data = write_table(d, true), unlabelled = write_table(d, false);
  auto r = run_rtls("nlos train --data " + data.string() + " --model xgb --features dist,rssi --out " +
                        (d / "m.json").string(),
                    "nlos-bad-feature");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown feature 'rssi'"), std::string::npos) << r.err;
  r = run_rtls("nlos train --data " + unlabelled.string() + " --model xgb --out " + (d / "m.json").string(),
               "nlos-no-labels");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no Label or class column"), std::string::npos) << r.err;
  r = run_rtls("nlos train --data " + data.string() + " --model forest --out " + (d / "m.json").string(),
               "nlos-bad-kind");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--model must be"), std::string::npos) << r.err;
  std::ofstream(d / "not_a_model.json") << "{\"format\": \"x\"}";
  r = run_rtls("nlos eval --data " + data.string() + " --model " + (d / "not_a_model.json").string(),
               "nlos-bad-model");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a channel model"), std::string::npos) << r.err;
  r = run_rtls("nlos eval --data " + data.string(), "nlos-eval-nothing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--model MODEL or --cv K"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test

namespace rtls::test {
namespace {

TEST(NlosCli, ImportUtilWritesATableAndFoldsByTest) {
  const auto dir = shared_data() / "util-nlos";
  if (shared_data().empty() || !std::filesystem::exists(dir)) GTEST_SKIP() << "shared data not found";
  const auto d = scratch_dir("nlos-cli-util");
  auto r = run_rtls("nlos import-util --dir " + dir.string() + " --out " + (d / "util.csv").string() +
                        " --write-folds " + (d / "folds.csv").string(),
                    "import-util");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 20);  // a header and 19 tests
  EXPECT_NE(r.out.find("metal-anTag-data-mp,anTag,metal,"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("19 tests, 96127 link readings"), std::string::npos) << r.err;
  // The table trains a model of the UTIL features; scoring it by test uses the folds as written.
  r = run_rtls("nlos eval --quiet --json --data " + (d / "util.csv").string() + " --cv 19 --folds " +
                   (d / "folds.csv").string() + " --kind nb --features util --classes 2 --predictions " +
                   (d / "pred.csv").string(),
               "util-cv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["fold_accuracy"].size(), 19u);
  std::ifstream pred(d / "pred.csv");
  std::string header;
  std::getline(pred, header);
  EXPECT_EQ(header, "fold,truth,class,p_LOS,p_NLOS");
  r = run_rtls("nlos import-util --dir " + d.string() + " --out " + (d / "none.csv").string(),
               "import-empty");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("no UTIL static test"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test
