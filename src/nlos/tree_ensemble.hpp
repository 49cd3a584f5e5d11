// A trained XGBoost forest laid out flat for prediction on the live path: no allocation, no call
// into the library per measurement. Built from the library's own JSON model; it walks the trees as
// XGBoost does (float features, x < split goes left, a missing value follows default_left) and sums
// each class's trees onto base_score, then softmax. Tests hold it to the library's predictions.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "rtls/nlos/channel_class.hpp"

namespace rtls::nlos::detail {

class TreeEnsemble {
 public:
  /// Throws std::runtime_error if the JSON is not a multi:softprob tree model (or, for classes = 1,
  /// a reg:squarederror one) with numeric splits.
  static TreeEnsemble from_xgboost_json(std::string_view model, int classes, int features);

  void probabilities(std::span<const float> x, ClassProbabilities& out) const;
  /// A regression model's prediction: base_score plus the sum of the leaves.
  double value(std::span<const float> x) const;
  size_t trees() const { return roots_.size(); }

 private:
  /// The leaf of tree t that x reaches.
  float leaf(size_t t, std::span<const float> x) const;

  struct Node {
    float value = 0.0f;  ///< split threshold, or the leaf's output
    int32_t left = -1;   ///< −1: a leaf
    int32_t right = -1;
    uint16_t feature = 0;
    bool default_left = false;
  };
  std::vector<Node> nodes_;
  std::vector<int32_t> roots_;  ///< first node of each tree
  std::vector<uint8_t> class_;  ///< class of each tree
  int classes_ = 3;
  float base_score_ = 0.5f;
};

}  // namespace rtls::nlos::detail
