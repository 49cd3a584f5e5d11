// Gradient-boosted trees through XGBoost's C API (Debian libxgboost-dev): private to the nlos layer.
#pragma once

#include <memory>
#include <string_view>

#include "rtls/nlos/classifier.hpp"

namespace rtls::nlos::detail {

std::unique_ptr<Classifier> train_xgboost(const LabelledSet& set, const TrainOptions& options);
std::unique_ptr<Classifier> restore_xgboost(ModelInfo info, std::string_view library_model);

}  // namespace rtls::nlos::detail
