// rtls nlos train --target error and rtls nlos eval of a range-error model (nlos/range_error.hpp):
// the regression of the bias an obstructed path adds, trained on a channel table with an error
// column (the simulator's diagnostics.csv has it as `excess`).
#pragma once

#include <string>

#include "rtls/nlos/classifier.hpp"

namespace rtls::cli {

int train_range_error_model(const std::string& data, const std::string& features, const std::string& out,
                            const nlos::TrainOptions& options, bool quiet);
/// Whether the file is a range-error model (its format field), not a channel classifier.
bool is_range_error_model(const std::string& path);
/// RMSE, MAE and mean of (truth − prediction), before (the error itself) and after correction.
int eval_range_error_model(const std::string& data, const std::string& model, bool json);

}  // namespace rtls::cli
