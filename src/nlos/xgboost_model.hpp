// Gradient-boosted trees through XGBoost's C API (Debian libxgboost-dev): private to the nlos layer.
#pragma once

#include <memory>
#include <string_view>

#include "rtls/nlos/classifier.hpp"
#include "rtls/nlos/range_error.hpp"

namespace rtls::nlos::detail {

std::unique_ptr<Classifier> train_xgboost(const LabelledSet& set, const TrainOptions& options);
std::unique_ptr<Classifier> restore_xgboost(ModelInfo info, std::string_view library_model);
std::unique_ptr<RangeErrorModel> train_xgboost_error(const ErrorSet& set, const TrainOptions& options);
std::unique_ptr<RangeErrorModel> restore_xgboost_error(ModelInfo info, std::string_view library_model);

}  // namespace rtls::nlos::detail
