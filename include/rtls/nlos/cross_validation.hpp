// K-fold cross-validation of a channel classifier, with folds that can be written out so that
// another toolkit (tools/nlos_sklearn.py) scores on exactly the same split. Two ways to fold:
//   stratified  each class shuffled (seeded) and dealt round-robin into k folds;
//   blocks      each class cut in k contiguous blocks in file order. The Bielefeld rows are in
//               recording order, so shuffled folds put neighbouring, nearly equal samples of one
//               walk into both train and test; blocks keep a stretch of recording out together,
//               closer to meeting a new place.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "rtls/nlos/classifier.hpp"
#include "rtls/nlos/metrics.hpp"

namespace rtls::nlos {

enum class FoldScheme : uint8_t { kStratified, kBlocks };
std::optional<FoldScheme> fold_scheme_by_name(std::string_view name);  ///< "stratified", "blocks"

/// Fold (0…k−1) of every row; k ≥ 2. Every fold gets ⌊n_c / k⌋ or ⌈n_c / k⌉ rows of each class c.
std::vector<int> assign_folds(std::span<const ChannelClass> y, int k, FoldScheme scheme, uint64_t seed = 1);

/// The rows of `set` whose fold is (keep == true) or is not (keep == false) `fold`.
LabelledSet fold_subset(const LabelledSet& set, std::span<const int> folds, int fold, bool keep);

struct CrossValidation {
  Confusion confusion;                ///< all folds together
  std::vector<double> fold_accuracy;  ///< per fold
  std::vector<ClassProbabilities> p;  ///< out-of-fold probabilities of every row
  double macro_auc = 0.0;             ///< one-vs-rest ROC AUC averaged over the classes
};

/// Trains on k − 1 folds and scores the held-out one, for every fold. progress(fold, k) before each.
CrossValidation cross_validate(ModelKind kind, const LabelledSet& set, std::span<const int> folds,
                               const TrainOptions& options = {},
                               const std::function<void(int fold, int k)>& progress = {});

/// Feature vectors of readings: rows whose features cannot be formed are left out; problems gets
/// their count and the first one's description (index and reason).
struct SetProblems {
  int skipped = 0;
  std::string first;
};
LabelledSet make_set(std::span<const ChannelReading> readings, std::span<const ChannelClass> labels,
                     const FeatureList& features, int classes, double power_constant = kDatasetPowerConstant,
                     SetProblems* problems = nullptr);

}  // namespace rtls::nlos
