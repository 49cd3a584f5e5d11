#include "rtls/nlos/classifier.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <random>

#include "rtls/nlos/cross_validation.hpp"
#include "rtls/nlos/metrics.hpp"
#include "rtls/nlos/model_file.hpp"
#include "support/test_support.hpp"

namespace rtls::nlos {
namespace {

// Three Gaussian classes in two features, well apart: any sane classifier gets nearly all right.
LabelledSet blobs(int n_per_class, int classes, uint64_t seed) {
  LabelledSet s;
  s.features = {Feature::kDist, Feature::kPowerDiff};
  s.classes = classes;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.5);
  const double centre[3][2] = {{4.0, 5.0}, {8.0, 12.0}, {13.0, 6.0}};
  for (int c = 0; c < classes; ++c)
    for (int i = 0; i < n_per_class; ++i) {
      s.x.push_back(centre[c][0] + noise(rng));
      s.x.push_back(centre[c][1] + noise(rng));
      s.y.push_back(static_cast<ChannelClass>(c));
    }
  return s;
}

TEST(XgboostClassifier, LearnsSeparableClassesAndGivesProbabilities) {
  for (int classes : {2, 3}) {
    const LabelledSet train_set = blobs(200, classes, 1);
    LabelledSet test = blobs(100, classes, 2);
    test.x[0] = kNaN;  // missing values follow each split's default branch, in both predictions
    test.x[3] = kNaN;
    int progress_calls = 0;
    TrainOptions o;
    o.rounds = 20;
    o.progress = [&](int done, int total) {
      ++progress_calls;
      EXPECT_EQ(total, 20);
      EXPECT_LE(done, total);
    };
    const auto model = train(ModelKind::kXgboost, train_set, o);
    EXPECT_EQ(progress_calls, 20);
    EXPECT_EQ(model->info().classes, classes);
    EXPECT_NE(model->info().library.find("xgboost 1."), std::string::npos) << model->info().library;
    std::vector<ClassProbabilities> batch;
    model->probabilities_batch(test, batch);
    ASSERT_EQ(batch.size(), test.rows());
    int right = 0;
    for (size_t i = 0; i < test.rows(); ++i) {
      ClassProbabilities p;
      const ChannelClass c = model->classify(test.row(i), &p);
      right += c == test.y[i];  // probabilities of one row come from the flat trees, of a batch from XGBoost
      double sum = 0.0;
      for (int k = 0; k < classes; ++k) {
        sum += p[static_cast<size_t>(k)];
        EXPECT_FLOAT_EQ(static_cast<float>(p[static_cast<size_t>(k)]),
                        static_cast<float>(batch[i][static_cast<size_t>(k)]));
      }
      EXPECT_NEAR(sum, 1.0, 1e-6);
      if (classes == 2) {
        EXPECT_EQ(p[2], 0.0);
      }
    }
    EXPECT_GE(right, static_cast<int>(0.98 * static_cast<double>(test.rows()))) << classes << " classes";
  }
}

TEST(LibraryClassifiers, ForestBayesSvmAndMlpLearnSeparableClasses) {
  for (ModelKind kind : {ModelKind::kForest, ModelKind::kBayes, ModelKind::kSvm, ModelKind::kMlp})
    for (int classes : {2, 3}) {
      const LabelledSet train_set = blobs(200, classes, 1), test = blobs(100, classes, 2);
      TrainOptions o;
      o.mlp_hidden = {16, 16};
      o.mlp_epochs = 100;
      const auto model = train(kind, train_set, o);
      const char* library = kind == ModelKind::kSvm ? "libsvm 3." : "opencv 4.";
      EXPECT_NE(model->info().library.find(library), std::string::npos) << model->info().library;
      EXPECT_EQ(model->info().scaling.empty(), kind == ModelKind::kForest);  // only trees need no scaling
      int right = 0;
      for (size_t i = 0; i < test.rows(); ++i) {
        ClassProbabilities p;
        right += model->classify(test.row(i), &p) == test.y[i];
        EXPECT_NEAR(p[0] + p[1] + p[2], 1.0, 1e-6);
      }
      EXPECT_GE(right, static_cast<int>(0.97 * static_cast<double>(test.rows())))
          << model_kind_name(kind) << " " << classes;
      // A saved model predicts what it predicted before, one row at a time as in a batch.
      const auto back = model_from_json(model_to_json(*model), "m.json");
      std::vector<ClassProbabilities> batch;
      back->probabilities_batch(test, batch);
      for (size_t i = 0; i < test.rows(); i += 13) {
        ClassProbabilities a, b;
        model->probabilities(test.row(i), a);
        back->probabilities(test.row(i), b);
        EXPECT_EQ(a, b) << model_kind_name(kind);
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR(batch[i][static_cast<size_t>(k)], a[static_cast<size_t>(k)], 1e-6);
        if (classes == 2) {
          EXPECT_EQ(a[2], 0.0);
        }
      }
    }
}

TEST(LibraryClassifiers, SvmProbabilitiesFollowTheDistanceToTheBoundary) {
  // Two classes along one feature: libsvm's Platt-scaled probability of NLOS rises monotonically
  // from one centre to the other and is near 1/2 halfway.
  const LabelledSet s = blobs(150, 2, 5);
  const auto model = train(ModelKind::kSvm, s);
  double previous = -1.0;
  for (double t = 0.0; t <= 1.0; t += 0.125) {
    const double f[2] = {4.0 + 4.0 * t, 5.0 + 7.0 * t};
    ClassProbabilities p;
    model->probabilities(f, p);
    EXPECT_GE(p[1], previous - 1e-9) << t;
    previous = p[1];
    if (t == 0.5) {
      EXPECT_NEAR(p[1], 0.5, 0.25);
    }
  }
  EXPECT_LT(previous, 1.0 + 1e-12);
  EXPECT_GT(previous, 0.95);
}

TEST(LibraryClassifiers, AModelFileOfAnotherLibraryIsRefused) {
  const LabelledSet s = blobs(60, 3, 6);
  const auto svm = train(ModelKind::kSvm, s);
  auto j = nlohmann::json::parse(model_to_json(*svm));
  j["model"] = "svm_type c_svc\nnonsense";
  EXPECT_THROW(model_from_json(j.dump(), "m.json"), std::runtime_error);
  auto wide = nlohmann::json::parse(model_to_json(*svm));
  wide["features"] = {"dist"};
  wide["scaling"] = {{"mean", {1.0}}, {"sd", {1.0}}};
  try {
    model_from_json(wide.dump(), "m.json");
    ADD_FAILURE() << "an SVM of 2 features loaded as one of 1";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("reads 2 features but its file lists 1"), std::string::npos)
        << e.what();
  }
  auto unscaled = nlohmann::json::parse(model_to_json(*svm));
  unscaled["scaling"] = nullptr;
  EXPECT_THROW(model_from_json(unscaled.dump(), "m.json"), std::runtime_error);
}

TEST(ModelFile, RoundTripGivesTheSameProbabilities) {
  const LabelledSet s = blobs(100, 3, 3);
  TrainOptions o;
  o.rounds = 10;
  const auto model = train(ModelKind::kXgboost, s, o);
  const auto path = rtls::test::scratch_dir("model_file_round_trip") / "m.json";
  save_model(*model, path, "blobs");
  const auto back = load_model(path);
  EXPECT_EQ(back->info().features, s.features);
  EXPECT_EQ(back->info().classes, 3);
  EXPECT_DOUBLE_EQ(back->info().power_constant, kDatasetPowerConstant);
  for (size_t i = 0; i < s.rows(); i += 17) {
    ClassProbabilities a, b;
    model->probabilities(s.row(i), a);
    back->probabilities(s.row(i), b);
    EXPECT_EQ(a, b);
  }
  const auto threshold = train(ModelKind::kThreshold, s);
  const auto t_back = model_from_json(model_to_json(*threshold), "t.json");
  EXPECT_EQ(t_back->info().kind, ModelKind::kThreshold);
  EXPECT_EQ(t_back->info().features, FeatureList{Feature::kPowerDiff});
}

TEST(ModelFile, AModelMeetsOnlyDataOfItsOwnFeatures) {
  const LabelledSet s = blobs(50, 3, 4);
  TrainOptions o;
  o.rounds = 3;
  const auto model = train(ModelKind::kXgboost, s, o);
  auto j = nlohmann::json::parse(model_to_json(*model));
  auto expect_error = [](const nlohmann::json& doc, const std::string& needle) {
    try {
      model_from_json(doc.dump(), "m.json");
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("m.json: ", 0), 0u) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  };
  auto three = j;
  three["features"] = {"dist", "power_diff", "cir_power"};
  expect_error(three, "reads 2 features but its file lists 3");
  auto unknown = j;
  unknown["features"] = {"dist", "rssi"};
  expect_error(unknown, "unknown feature \"rssi\"");
  auto format = j;
  format["format"] = "something else";
  expect_error(format, "not a channel model");
  auto classes = j;
  classes["classes"] = 4;
  expect_error(classes, "classes must be 2 or 3");
  auto scaling = j;
  scaling["scaling"] = {{"mean", {1.0}}, {"sd", {1.0}}};
  expect_error(scaling, "one mean and one sd per feature");
  auto garbage = j;
  garbage["model"] = "{not json";
  expect_error(garbage, "xgboost");
  EXPECT_THROW(model_from_json("[1,2]", "m.json"), std::runtime_error);
  EXPECT_THROW(load_model("/nonexistent/m.json"), std::runtime_error);
}

TEST(CrossValidation, FoldsAreBalancedPerClassAndBlocksAreContiguous) {
  std::vector<ChannelClass> y;
  for (int i = 0; i < 103; ++i) y.push_back(ChannelClass::kLos);
  for (int i = 0; i < 50; ++i) y.push_back(ChannelClass::kNlos);
  for (FoldScheme scheme : {FoldScheme::kStratified, FoldScheme::kBlocks}) {
    const auto f = assign_folds(y, 5, scheme, 9);
    int count[5][2] = {};
    for (size_t i = 0; i < y.size(); ++i) ++count[f[i]][static_cast<int>(y[i])];
    for (auto& c : count) {
      EXPECT_TRUE(c[0] == 20 || c[0] == 21);
      EXPECT_EQ(c[1], 10);
    }
    if (scheme == FoldScheme::kBlocks) {
      for (size_t i = 1; i < 103; ++i) EXPECT_GE(f[i], f[i - 1]);
    }
  }
  EXPECT_EQ(assign_folds(y, 5, FoldScheme::kStratified, 9), assign_folds(y, 5, FoldScheme::kStratified, 9));
  EXPECT_NE(assign_folds(y, 5, FoldScheme::kStratified, 9), assign_folds(y, 5, FoldScheme::kStratified, 10));
  EXPECT_THROW(assign_folds(y, 1, FoldScheme::kBlocks), std::invalid_argument);
}

TEST(CrossValidation, RocAucOfKnownRankings) {
  const double s[] = {0.1, 0.4, 0.35, 0.8};
  const bool pos[] = {false, false, true, true};
  EXPECT_DOUBLE_EQ(roc_auc(s, pos), 0.75);
  const double tied[] = {0.5, 0.5, 0.5, 0.5};
  EXPECT_DOUBLE_EQ(roc_auc(tied, pos), 0.5);
  const double perfect[] = {0.0, 0.1, 0.9, 1.0};
  EXPECT_DOUBLE_EQ(roc_auc(perfect, pos), 1.0);
  const bool none[] = {false, false, false, false};
  EXPECT_TRUE(std::isnan(roc_auc(s, none)));
}

}  // namespace
}  // namespace rtls::nlos
