// Scores of a classifier on labelled measurements: the confusion matrix (rows = true class, columns
// = predicted) and what is read from it. Accuracy equals micro-averaged F1 for single-label
// problems; macro-F1 is the mean of the per-class F1 (a class that never occurs and is never
// predicted is left out of the mean). The cell that matters most for mitigation is true NLOS
// predicted LOS: that range then gains weight (nlos-identification.md §5.7).
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "rtls/nlos/channel_class.hpp"

namespace rtls::nlos {

struct ClassScores {
  double precision = 0.0, recall = 0.0, f1 = 0.0;
  int64_t support = 0;  ///< true members of the class
};

class Confusion {
 public:
  explicit Confusion(int classes = kMaxClasses) : classes_(classes) {}
  void add(ChannelClass truth, ChannelClass predicted) { ++cells_[index(truth)][index(predicted)]; }
  int64_t at(ChannelClass truth, ChannelClass predicted) const {
    return cells_[index(truth)][index(predicted)];
  }
  int classes() const { return classes_; }
  int64_t total() const;
  double accuracy() const;
  ClassScores scores(ChannelClass c) const;
  double macro_f1() const;
  /// Adds another matrix's counts (the folds of a cross-validation).
  void merge(const Confusion& other);

 private:
  static size_t index(ChannelClass c) { return static_cast<size_t>(c); }
  int classes_;
  std::array<std::array<int64_t, kMaxClasses>, kMaxClasses> cells_{};
};

/// Area under the ROC curve of a score for "positive" (ties count one half; Mann–Whitney).
/// NaN if either side is empty.
double roc_auc(std::span<const double> score, std::span<const bool> positive);

}  // namespace rtls::nlos
