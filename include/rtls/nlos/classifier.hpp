// One interface for every channel classifier (nlos-identification.md §11): a model knows the
// features it was trained on (and their scaling), the number of classes (2: LOS/NLOS, 3: with MP)
// and the library that trained it, and gives class probabilities per measurement. Models come from
// maintained libraries (XGBoost's C API for boosted trees, libsvm for the SVM, OpenCV's ml module
// for the random forest, normal Bayes and MLP) and the power-threshold rule, so that the rule is scored
// through the same code as the learned models. A model file (model_file.hpp) carries all of ModelInfo, so
// that a model meets only data prepared the way it was trained.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/nlos/channel_class.hpp"
#include "rtls/nlos/features.hpp"

namespace rtls::nlos {

enum class ModelKind : uint8_t { kThreshold, kXgboost, kForest, kBayes, kSvm, kMlp };
std::string_view model_kind_name(ModelKind k);  ///< "threshold", "xgb", "rf", "nb", "svm", "mlp"
std::optional<ModelKind> model_kind_by_name(std::string_view name);

/// z = (x − mean) / sd per feature; empty = none (trees do not need it).
struct Scaling {
  std::vector<double> mean, sd;
  bool empty() const { return mean.empty(); }
  double apply(size_t j, double x) const { return empty() ? x : (x - mean[j]) / sd[j]; }
};

struct ModelInfo {
  ModelKind kind = ModelKind::kThreshold;
  int classes = 3;                                ///< 2 (LOS, NLOS) or 3 (LOS, NLOS, MP)
  FeatureList features;                           ///< in the order the model reads them
  double power_constant = kDatasetPowerConstant;  ///< A of the levels it was trained with
  Scaling scaling;
  std::string library;  ///< e.g. "xgboost 1.7.4"
};

/// Feature vectors (one row each, ModelInfo::features order) and their classes.
struct LabelledSet {
  FeatureList features;
  int classes = 3;
  std::vector<double> x;  ///< row-major, rows × features.size()
  std::vector<ChannelClass> y;
  size_t rows() const { return y.size(); }
  std::span<const double> row(size_t i) const { return {x.data() + i * features.size(), features.size()}; }
};

/// Mean and population sd of each feature of the set (a constant feature keeps sd 1).
Scaling fit_scaling(const LabelledSet& set);

class Classifier {
 public:
  explicit Classifier(ModelInfo info) : info_(std::move(info)) {}
  virtual ~Classifier() = default;
  Classifier(const Classifier&) = delete;
  Classifier& operator=(const Classifier&) = delete;

  const ModelInfo& info() const { return info_; }
  /// Probabilities of the classes for one feature vector (info().features order, unscaled).
  virtual void probabilities(std::span<const double> features, ClassProbabilities& out) const = 0;
  /// Probabilities of every row of a set, in one call to the library where it has one.
  virtual void probabilities_batch(const LabelledSet& set, std::vector<ClassProbabilities>& out) const;
  /// The library's own serialisation of the model (what model_file.hpp stores).
  virtual std::string library_model() const = 0;

  /// The most probable class (ties: the lower class, i.e. LOS before NLOS before MP).
  ChannelClass classify(std::span<const double> features, ClassProbabilities* p = nullptr) const;

 private:
  ModelInfo info_;
};

struct TrainOptions {
  int rounds = 100;       ///< boosting rounds (trees per class)
  int forest_trees = 50;  ///< trees of a random forest (the dissertation's 50)
  int max_leaves = 31;    ///< leaves per tree (leaf-wise growth, as LightGBM's default)
  double learning_rate = 0.1;
  double svm_c = 1.0;      ///< SVM box constraint (scikit-learn's default)
  double svm_gamma = 0.0;  ///< RBF γ; 0: 1/d on standardised features (scikit-learn's "scale")
  std::vector<int> mlp_hidden = {128, 128, 128};  ///< the dissertation's three layers of 128
  int mlp_epochs = 300;                           ///< RPROP iterations over the whole set
  int threads = 1;  ///< library threads (1: results do not depend on the machine)
  uint64_t seed = 1;
  std::function<void(int done, int total)> progress;  ///< called as training advances
};

/// Trains a model of `kind` on the set (2 or 3 classes as set.classes). Throws std::runtime_error
/// with the library's message if it fails, std::invalid_argument for an empty set or a class count
/// the kind does not support.
std::unique_ptr<Classifier> train(ModelKind kind, const LabelledSet& set, const TrainOptions& options = {});

/// Rebuilds a model from its info and the library's serialisation (model_file.hpp). Throws
/// std::runtime_error naming what does not fit.
std::unique_ptr<Classifier> restore(ModelInfo info, std::string_view library_model);

}  // namespace rtls::nlos
