#include "rtls/nlos/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

namespace rtls::nlos {

std::optional<FoldScheme> fold_scheme_by_name(std::string_view name) {
  if (name == "stratified") return FoldScheme::kStratified;
  if (name == "blocks") return FoldScheme::kBlocks;
  return std::nullopt;
}

std::vector<int> assign_folds(std::span<const ChannelClass> y, int k, FoldScheme scheme, uint64_t seed) {
  if (k < 2) throw std::invalid_argument("cross-validation needs at least 2 folds");
  std::vector<int> fold(y.size(), 0);
  std::mt19937_64 rng(seed);
  for (int c = 0; c < kMaxClasses; ++c) {
    std::vector<size_t> rows;
    for (size_t i = 0; i < y.size(); ++i)
      if (static_cast<int>(y[i]) == c) rows.push_back(i);
    if (scheme == FoldScheme::kStratified) std::shuffle(rows.begin(), rows.end(), rng);
    const size_t n = rows.size();
    for (size_t j = 0; j < n; ++j)
      fold[rows[j]] = scheme == FoldScheme::kStratified ? static_cast<int>(j % static_cast<size_t>(k))
                                                        : static_cast<int>(j * static_cast<size_t>(k) / n);
  }
  return fold;
}

LabelledSet fold_subset(const LabelledSet& set, std::span<const int> folds, int fold, bool keep) {
  LabelledSet out;
  out.features = set.features;
  out.classes = set.classes;
  const size_t d = set.features.size();
  for (size_t i = 0; i < set.rows(); ++i) {
    if ((folds[i] == fold) != keep) continue;
    out.y.push_back(set.y[i]);
    out.x.insert(out.x.end(), set.x.begin() + static_cast<std::ptrdiff_t>(i * d),
                 set.x.begin() + static_cast<std::ptrdiff_t>((i + 1) * d));
  }
  return out;
}

CrossValidation cross_validate(ModelKind kind, const LabelledSet& set, std::span<const int> folds,
                               const TrainOptions& options, const std::function<void(int, int)>& progress) {
  if (folds.size() != set.rows()) throw std::invalid_argument("one fold per row");
  const int k = folds.empty() ? 0 : *std::max_element(folds.begin(), folds.end()) + 1;
  CrossValidation cv;
  cv.confusion = Confusion(set.classes);
  cv.p.assign(set.rows(), ClassProbabilities{});
  for (int f = 0; f < k; ++f) {
    if (progress) progress(f, k);
    const LabelledSet train_set = fold_subset(set, folds, f, false), test = fold_subset(set, folds, f, true);
    if (test.rows() == 0) continue;
    const auto model = train(kind, train_set, options);
    std::vector<ClassProbabilities> p;
    model->probabilities_batch(test, p);
    Confusion fold_confusion(set.classes);
    size_t j = 0;
    for (size_t i = 0; i < set.rows(); ++i) {
      if (folds[i] != f) continue;
      cv.p[i] = p[j];
      fold_confusion.add(set.y[i], most_probable(p[j], set.classes));
      ++j;
    }
    cv.fold_accuracy.push_back(fold_confusion.accuracy());
    cv.confusion.merge(fold_confusion);
  }
  std::vector<double> score(set.rows());
  const std::unique_ptr<bool[]> pos(new bool[set.rows()]);  // std::vector<bool> has no span
  double auc_sum = 0.0;
  int auc_n = 0;
  for (int c = 0; c < set.classes; ++c) {
    for (size_t i = 0; i < set.rows(); ++i) {
      score[i] = cv.p[i][static_cast<size_t>(c)];
      pos[i] = static_cast<int>(set.y[i]) == c;
    }
    const double auc = roc_auc(score, std::span<const bool>(pos.get(), set.rows()));
    if (std::isfinite(auc)) {
      auc_sum += auc;
      ++auc_n;
    }
    if (set.classes == 2) break;  // binary: the AUC of the one score (LOS vs NLOS)
  }
  cv.macro_auc = auc_n > 0 ? auc_sum / auc_n : std::nan("");
  return cv;
}

LabelledSet make_set(std::span<const ChannelReading> readings, std::span<const ChannelClass> labels,
                     const FeatureList& features, int classes, double power_constant, SetProblems* problems) {
  LabelledSet out;
  out.features = features;
  out.classes = classes;
  std::vector<double> row(features.size());
  for (size_t i = 0; i < readings.size(); ++i) {
    if (const auto bad = extract_features(readings[i], features, row, power_constant)) {
      if (problems != nullptr) {
        if (problems->skipped++ == 0)
          problems->first = "row " + std::to_string(i + 1) + ": " + describe(*bad);
      }
      continue;
    }
    out.x.insert(out.x.end(), row.begin(), row.end());
    out.y.push_back(classes == 2 ? binary(labels[i]) : labels[i]);
  }
  return out;
}

}  // namespace rtls::nlos
