// Random forest and normal Bayes through OpenCV's ml module (Debian libopencv-ml-dev): private to
// the nlos layer.
#pragma once

#include <memory>
#include <string_view>

#include "rtls/nlos/classifier.hpp"

namespace rtls::nlos::detail {

std::unique_ptr<Classifier> train_opencv(ModelKind kind, const LabelledSet& set, const TrainOptions& options);
std::unique_ptr<Classifier> restore_opencv(ModelInfo info, std::string_view library_model);

}  // namespace rtls::nlos::detail
