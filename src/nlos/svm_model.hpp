// Support vector machine through libsvm (Debian libsvm-dev): private to the nlos layer.
#pragma once

#include <memory>
#include <string_view>

#include "rtls/nlos/classifier.hpp"

namespace rtls::nlos::detail {

std::unique_ptr<Classifier> train_svm(const LabelledSet& set, const TrainOptions& options);
std::unique_ptr<Classifier> restore_svm(ModelInfo info, std::string_view library_model);

}  // namespace rtls::nlos::detail
