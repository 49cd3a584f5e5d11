#include "tree_ensemble.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace rtls::nlos::detail {

TreeEnsemble TreeEnsemble::from_xgboost_json(std::string_view model, int classes, int features) {
  const auto j = nlohmann::json::parse(model, nullptr, false);
  auto fail = [](const std::string& what) -> void { throw std::runtime_error("xgboost model: " + what); };
  if (j.is_discarded()) fail("not JSON");
  try {
    const auto& learner = j.at("learner");
    const auto& param = learner.at("learner_model_param");
    if (classes == 1) {
      if (learner.at("objective").at("name") != "reg:squarederror") fail("objective is not reg:squarederror");
    } else {
      if (learner.at("objective").at("name") != "multi:softprob") fail("objective is not multi:softprob");
      if (std::stoi(param.at("num_class").get<std::string>()) != classes)
        fail("class count differs from its file");
    }
    TreeEnsemble e;
    e.classes_ = classes;
    e.base_score_ = std::stof(param.at("base_score").get<std::string>());
    const auto& m = learner.at("gradient_booster").at("model");
    const auto& trees = m.at("trees");
    const auto& info = m.at("tree_info");
    if (trees.size() != info.size()) fail("tree_info does not match the trees");
    for (size_t t = 0; t < trees.size(); ++t) {
      const auto& tree = trees[t];
      const auto left = tree.at("left_children").get<std::vector<int32_t>>();
      const auto right = tree.at("right_children").get<std::vector<int32_t>>();
      const auto split = tree.at("split_indices").get<std::vector<int64_t>>();
      const auto cond = tree.at("split_conditions").get<std::vector<float>>();
      const auto dflt = tree.at("default_left").get<std::vector<int>>();
      const auto type = tree.at("split_type").get<std::vector<int>>();
      const size_t n = left.size();
      if (right.size() != n || split.size() != n || cond.size() != n || dflt.size() != n || n == 0)
        fail("tree " + std::to_string(t) + " has arrays of different lengths");
      const int c = info[t].get<int>();
      if (c < 0 || c >= classes) fail("tree " + std::to_string(t) + " belongs to no class");
      const auto base = static_cast<int32_t>(e.nodes_.size());
      e.roots_.push_back(base);
      e.class_.push_back(static_cast<uint8_t>(c));
      for (size_t i = 0; i < n; ++i) {
        Node node;
        node.value = cond[i];
        const bool leaf = left[i] < 0;
        if (!leaf) {
          if (left[i] >= static_cast<int32_t>(n) || right[i] < 0 || right[i] >= static_cast<int32_t>(n) ||
              left[i] <= static_cast<int32_t>(i) || right[i] <= static_cast<int32_t>(i))
            fail("tree " + std::to_string(t) + " is not a tree");
          if (split[i] < 0 || split[i] >= features) fail("a split reads a feature the model does not have");
          if (!type.empty() && type[i] != 0) fail("categorical splits are not supported");
          node.left = base + left[i];
          node.right = base + right[i];
          node.feature = static_cast<uint16_t>(split[i]);
          node.default_left = dflt[i] != 0;
        }
        e.nodes_.push_back(node);
      }
    }
    return e;
  } catch (const nlohmann::json::exception& ex) {
    fail(ex.what());
  } catch (const std::logic_error& ex) {  // stoi / stof
    fail(ex.what());
  }
  return {};
}

float TreeEnsemble::leaf(size_t t, std::span<const float> x) const {
  const Node* node = &nodes_[static_cast<size_t>(roots_[t])];
  while (node->left >= 0) {
    const float v = x[node->feature];
    const bool go_left = std::isnan(v) ? node->default_left : v < node->value;
    node = &nodes_[static_cast<size_t>(go_left ? node->left : node->right)];
  }
  return node->value;
}

double TreeEnsemble::value(std::span<const float> x) const {
  float sum = 0.0f;
  for (size_t t = 0; t < roots_.size(); ++t) sum += leaf(t, x);
  return static_cast<double>(base_score_) + static_cast<double>(sum);
}

void TreeEnsemble::probabilities(std::span<const float> x, ClassProbabilities& out) const {
  ClassProbabilities margin{};
  for (int c = 0; c < classes_; ++c) margin[static_cast<size_t>(c)] = base_score_;
  std::array<float, kMaxClasses> sum{};
  for (size_t t = 0; t < roots_.size(); ++t) sum[class_[t]] += leaf(t, x);
  double top = -INFINITY;
  for (int c = 0; c < classes_; ++c) {
    margin[static_cast<size_t>(c)] += sum[static_cast<size_t>(c)];
    top = std::max(top, margin[static_cast<size_t>(c)]);
  }
  double total = 0.0;
  out = {};
  for (int c = 0; c < classes_; ++c) {
    out[static_cast<size_t>(c)] = std::exp(margin[static_cast<size_t>(c)] - top);
    total += out[static_cast<size_t>(c)];
  }
  for (int c = 0; c < classes_; ++c) out[static_cast<size_t>(c)] /= total;
}

}  // namespace rtls::nlos::detail
