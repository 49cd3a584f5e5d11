#include "rtls/nlos/classifier.hpp"

#include <cmath>
#include <stdexcept>

#include "opencv_models.hpp"
#include "rtls/nlos/power_threshold.hpp"
#include "svm_model.hpp"
#include "xgboost_model.hpp"

namespace rtls::nlos {
namespace {

// The power-threshold rule as a model: it reads RX − FP only, and its probabilities are 0 or 1.
class ThresholdModel final : public Classifier {
 public:
  explicit ThresholdModel(ModelInfo info) : Classifier(std::move(info)) {}
  void probabilities(std::span<const double> f, ClassProbabilities& out) const override {
    const PowerThreshold rule;
    const ChannelClass c = info().classes == 2 ? classify_binary(rule, f[0]) : classify_three(rule, f[0]);
    out = {};
    out[static_cast<size_t>(c)] = 1.0;
  }
  std::string library_model() const override { return "{\"los_below\":6,\"nlos_above\":10}"; }
};

ModelInfo threshold_info(int classes) {
  ModelInfo info;
  info.kind = ModelKind::kThreshold;
  info.classes = classes;
  info.features = {Feature::kPowerDiff};
  info.library = "uwb-rtls power threshold (DW1000 User Manual: LOS < 6 dB, NLOS > 10 dB)";
  return info;
}

}  // namespace

std::string_view model_kind_name(ModelKind k) {
  switch (k) {
    case ModelKind::kThreshold:
      return "threshold";
    case ModelKind::kXgboost:
      return "xgb";
    case ModelKind::kForest:
      return "rf";
    case ModelKind::kBayes:
      return "nb";
    case ModelKind::kSvm:
      return "svm";
    case ModelKind::kMlp:
      return "mlp";
  }
  return "?";
}

std::optional<ModelKind> model_kind_by_name(std::string_view name) {
  for (ModelKind k : {ModelKind::kThreshold, ModelKind::kXgboost, ModelKind::kForest, ModelKind::kBayes,
                      ModelKind::kSvm, ModelKind::kMlp})
    if (name == model_kind_name(k)) return k;
  return std::nullopt;
}

Scaling fit_scaling(const LabelledSet& set) {
  const size_t d = set.features.size(), n = set.rows();
  Scaling s;
  s.mean.assign(d, 0.0);
  s.sd.assign(d, 0.0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < d; ++j) s.mean[j] += set.x[i * d + j] / static_cast<double>(n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < d; ++j)
      s.sd[j] += std::pow(set.x[i * d + j] - s.mean[j], 2) / static_cast<double>(n);
  for (double& v : s.sd) v = v > 0.0 ? std::sqrt(v) : 1.0;  // a constant feature stays as it is
  return s;
}

void Classifier::probabilities_batch(const LabelledSet& set, std::vector<ClassProbabilities>& out) const {
  out.resize(set.rows());
  for (size_t i = 0; i < set.rows(); ++i) probabilities(set.row(i), out[i]);
}

ChannelClass Classifier::classify(std::span<const double> features, ClassProbabilities* p) const {
  ClassProbabilities local;
  ClassProbabilities& q = p != nullptr ? *p : local;
  probabilities(features, q);
  return most_probable(q, info_.classes);
}

std::unique_ptr<Classifier> train(ModelKind kind, const LabelledSet& set, const TrainOptions& options) {
  if (set.classes != 2 && set.classes != 3)
    throw std::invalid_argument("a channel classifier has 2 or 3 classes, not " +
                                std::to_string(set.classes));
  if (set.rows() == 0) throw std::invalid_argument("no training rows");
  switch (kind) {
    case ModelKind::kThreshold:
      return std::make_unique<ThresholdModel>(threshold_info(set.classes));
    case ModelKind::kXgboost:
      return detail::train_xgboost(set, options);
    case ModelKind::kSvm:
      return detail::train_svm(set, options);
    case ModelKind::kForest:
    case ModelKind::kBayes:
    case ModelKind::kMlp:
      return detail::train_opencv(kind, set, options);
  }
  throw std::invalid_argument("unknown model kind");
}

std::unique_ptr<Classifier> restore(ModelInfo info, std::string_view library_model) {
  if (info.classes != 2 && info.classes != 3)
    throw std::runtime_error("a channel classifier has 2 or 3 classes, not " + std::to_string(info.classes));
  switch (info.kind) {
    case ModelKind::kThreshold:
      if (info.features != FeatureList{Feature::kPowerDiff})
        throw std::runtime_error("the threshold model reads power_diff only");
      return std::make_unique<ThresholdModel>(std::move(info));
    case ModelKind::kXgboost:
      return detail::restore_xgboost(std::move(info), library_model);
    case ModelKind::kSvm:
      return detail::restore_svm(std::move(info), library_model);
    case ModelKind::kForest:
    case ModelKind::kBayes:
    case ModelKind::kMlp:
      return detail::restore_opencv(std::move(info), library_model);
  }
  throw std::runtime_error("unknown model kind");
}

}  // namespace rtls::nlos
