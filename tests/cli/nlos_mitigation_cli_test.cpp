// NLOS mitigation in simulation through the real binary: a channel model trained on the receive
// diagnostics of one seed of the study hall (scenarios/nlos-hall.yaml) mitigates another seed, and
// every estimator gets closer to the truth than without it (docs/nlos.md, "Mitigation in simulation").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/cli_support.hpp"
#include "rtls/core/types.hpp"

namespace rtls::test {
namespace {

constexpr const char* kFeatures =
    "fp_ampl1,fp_ampl2,fp_ampl3,cir_power,std_noise,rxpacc,fp_level,rx_level,power_diff";

double rmse(const std::filesystem::path& d, const std::string& fixes) {
  const auto r =
      run_rtls("eval --json --estimate " + (d / fixes).string() + " --truth " + (d / "truth.csv").string(),
               "eval-" + fixes);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out)["rmse_3d"].get<double>();
}

int flagged(const std::filesystem::path& fixes) {
  std::ifstream in(fixes);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.find(",nlos,") != std::string::npos;
  return n;
}

TEST(NlosMitigationCli, ATrainedModelBringsEveryEstimatorCloser) {
  const auto d = scratch_dir("nlos-mitigation-cli");
  const std::string scenario = (source_dir() / "scenarios" / "nlos-hall.yaml").string();
  const auto train = d / "train", test = d / "test";
  ASSERT_EQ(run_rtls("simulate --quiet --duration 30 --seed 101 --scenario " + scenario + " --out " +
                         train.string(),
                     "sim-train")
                .exit_code,
            0);
  ASSERT_EQ(
      run_rtls("simulate --quiet --duration 30 --seed 7 --scenario " + scenario + " --out " + test.string(),
               "sim-test")
          .exit_code,
      0);
  const auto model = d / "model.json";
  auto r =
      run_rtls("nlos train --quiet --classes 2 --model xgb --rounds 30 --features " + std::string(kFeatures) +
                   " --data " + (train / "diagnostics.csv").string() + " --out " + model.string(),
               "nlos-train-sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Scored on the other seed's links, whose labels it never saw.
  r = run_rtls(
      "nlos eval --json --data " + (test / "diagnostics.csv").string() + " --model " + model.string(),
      "nlos-eval-sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(nlohmann::json::parse(r.out)["accuracy"].get<double>(), 0.97);

  const std::string in =
      " --anchors " + (test / "anchors.csv").string() + " --input " + (test / "ranges.csv").string();
  const std::string nlos =
      " --nlos-model " + model.string() + " --diagnostics " + (test / "diagnostics.csv").string();
  struct Run {
    std::string name, command;
  };
  const Run runs[] = {
      {"gn", "solve --method gn"}, {"robust", "solve --method robust"}, {"ekf", "track --filter ekf"}};
  for (const Run& run : runs) {
    r = run_rtls(run.command + in + " --out " + (test / (run.name + "-none.csv")).string(),
                 run.name + "-none");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_rtls(run.command + in + nlos + " --out " + (test / (run.name + "-weight.csv")).string(),
                 run.name + "-weight");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("NLOS: "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("without diagnostics"), std::string::npos) << r.err;
    const double none = rmse(test, run.name + "-none.csv"), weighted = rmse(test, run.name + "-weight.csv");
    EXPECT_LT(weighted, 0.9 * none) << run.name << ": " << weighted << " against " << none;
    EXPECT_GT(flagged(test / (run.name + "-weight.csv")), 0) << run.name;
    EXPECT_EQ(flagged(test / (run.name + "-none.csv")), 0) << run.name;
  }
  // The robust solver alone does less than the weights (the comparison the issue asks for).
  EXPECT_LT(rmse(test, "gn-weight.csv"), rmse(test, "robust-none.csv"));

  // Correction by a range-error regression trained on the same training seed's `excess`.
  const auto bias = d / "bias.json";
  r = run_rtls("nlos train --quiet --target error --rounds 50 --features " + std::string(kFeatures) +
                   " --data " + (train / "diagnostics.csv").string() + " --out " + bias.string(),
               "nlos-train-bias");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_rtls("nlos eval --json --data " + (test / "diagnostics.csv").string() + " --model " + bias.string(),
               "nlos-eval-bias");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto spread = nlohmann::json::parse(r.out);
  EXPECT_LT(spread["after"]["rmse"].get<double>(), 0.8 * spread["before"]["rmse"].get<double>()) << r.out;
  EXPECT_LT(std::abs(spread["after"]["mean"].get<double>()), 0.05) << r.out;
  r = run_rtls("track --filter ekf" + in + nlos + " --mitigation correct --bias-model " + bias.string() +
                   " --out " + (test / "ekf-correct.csv").string(),
               "ekf-correct");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(" corrected in "), std::string::npos) << r.err;
  EXPECT_LT(rmse(test, "ekf-correct.csv"), rmse(test, "ekf-none.csv"));
}

// Anchor self-calibration of scenarios/nlos-survey.yaml, whose frame is the site frame: a metal
// cabinet lengthens four of the 28 pairs; judged from their diagnostics (a model trained on a
// walker's links of another seed), their σ widens and the map comes back to within a few cm.
double map_error(const std::string& json_text) {
  const auto j = nlohmann::json::parse(json_text);
  const std::map<std::string, Vec3> truth{{"1", {0, 0, 0}},   {"2", {8, 0, 0}},   {"3", {8, 8, 0}},
                                          {"4", {0, 8, 2.8}}, {"5", {4, 0, 2.9}}, {"6", {8, 4, 2.7}},
                                          {"7", {4, 8, 2.6}}, {"8", {0, 4, 1.5}}};
  double se = 0.0;
  for (const auto& a : j["anchors"]) {
    const Vec3 p{a["x"].get<double>(), a["y"].get<double>(), a["z"].get<double>()};
    se += (p - truth.at(a["id"].get<std::string>())).squaredNorm();
  }
  return std::sqrt(se / static_cast<double>(j["anchors"].size()));
}

TEST(NlosMitigationCli, CalibrationWidensTheBlockedPairs) {
  const auto d = scratch_dir("nlos-mitigation-calibrate");
  const std::string scenario = (source_dir() / "scenarios" / "nlos-survey.yaml").string();
  ASSERT_EQ(run_rtls("simulate --quiet --seed 2 --scenario " + scenario + " --out " + (d / "train").string(),
                     "sim-2")
                .exit_code,
            0);
  ASSERT_EQ(run_rtls("simulate --quiet --seed 1 --scenario " + scenario + " --out " + (d / "site").string(),
                     "sim-1")
                .exit_code,
            0);
  const auto model = d / "model.json";
  ASSERT_EQ(run_rtls("nlos train --quiet --classes 2 --rounds 30 --features " + std::string(kFeatures) +
                         " --data " + (d / "train" / "diagnostics.csv").string() + " --out " + model.string(),
                     "train")
                .exit_code,
            0);
  const std::string ranges = " --json --inter-anchor " + (d / "site" / "inter_anchor.csv").string();
  // Each on its own puts the blocked pairs right: the classifier's widened σ in a single fit
  // (--no-search), and the consensus search without a classifier (the default).
  auto plain = run_rtls("calibrate" + ranges + " --no-search", "calibrate-plain");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  auto judged = run_rtls("calibrate" + ranges + " --no-search --nlos-model " + model.string() +
                             " --diagnostics " + (d / "site" / "inter_anchor_diagnostics.csv").string(),
                         "calibrate-nlos");
  ASSERT_EQ(judged.exit_code, 0) << judged.err;
  EXPECT_NE(judged.err.find("20 judged not LOS had their sigma x 10"), std::string::npos) << judged.err;
  const double before = map_error(plain.out), after = map_error(judged.out);
  EXPECT_GT(before, 0.08) << "the cabinet should pull the single plain fit";
  EXPECT_LT(after, 0.05);
  EXPECT_LT(after, 0.4 * before);
  auto searched = run_rtls("calibrate" + ranges, "calibrate-search");
  ASSERT_EQ(searched.exit_code, 0) << searched.err;
  EXPECT_LT(map_error(searched.out), 0.05);
  // Only with --inter-anchor.
  auto r =
      run_rtls("calibrate --procedure x --nlos-model " + model.string() + " --diagnostics x.csv", "misuse");
  EXPECT_NE(r.exit_code, 0);
}

TEST(NlosMitigationCli, MisuseIsANamedError) {
  const auto d = scratch_dir("nlos-mitigation-misuse");
  const std::string scenario = (source_dir() / "scenarios" / "nlos-hall.yaml").string();
  ASSERT_EQ(run_rtls("simulate --quiet --duration 2 --scenario " + scenario + " --out " + d.string(), "sim")
                .exit_code,
            0);
  const std::string in =
      " --anchors " + (d / "anchors.csv").string() + " --input " + (d / "ranges.csv").string();
  auto r = run_rtls("solve --method gn" + in + " --nlos-model " + (d / "none.json").string(), "model-alone");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--diagnostics"), std::string::npos) << r.err;
  r = run_rtls("solve --method gn" + in + " --nlos-model " + (d / "none.json").string() + " --diagnostics " +
                   (d / "diagnostics.csv").string(),
               "missing-model");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("none.json"), std::string::npos) << r.err;
  // A model that reads dist: TDOA links have no range, the ranges here do; a model of the Bielefeld
  // features needs fp_index, which the simulator does not write: every record is unreadable, counted.
  const auto table = d / "table.csv";
  {
    std::ofstream out(table);
    out << "Dist,FP,FPAmp1,FPAmp2,FPAmp3,CIR,stdN,maxN,preamCnt,Label\n";
    for (int i = 0; i < 40; ++i)
      out << 3 + i % 5 << ",47000," << (i % 2 ? 900 : 2000) << ",900,800," << (i % 2 ? 150 : 300)
          << ",12,300,123," << 1 + i % 2 << "\n";
  }
  const auto model = d / "bielefeld.json";
  ASSERT_EQ(run_rtls("nlos train --quiet --model xgb --rounds 5 --classes 2 --data " + table.string() +
                         " --out " + model.string(),
                     "train-bielefeld")
                .exit_code,
            0);
  r = run_rtls("solve --method gn" + in + " --nlos-model " + model.string() + " --diagnostics " +
                   (d / "diagnostics.csv").string() + " --mitigation weight",
               "unreadable");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("unreadable (first: tag "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fp_index is missing"), std::string::npos) << r.err;
  r = run_rtls("solve --method gn" + in + " --nlos-model " + model.string() + " --diagnostics " +
                   (d / "diagnostics.csv").string() + " --mitigation drop",
               "bad-mode");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("weight, scale, exclude, correct or none"), std::string::npos) << r.err;
  r = run_rtls("solve --method gn" + in + " --nlos-model " + model.string() + " --diagnostics " +
                   (d / "diagnostics.csv").string() + " --mitigation correct",
               "correct-without-bias");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--bias-model"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rtls::test
