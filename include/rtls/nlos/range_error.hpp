// Range-error regression: the extra path length (m) a blocked or reflected path adds to a range,
// predicted from the same receive diagnostics as the classifiers, so that mitigation can correct a
// measurement instead of only down-weighting it (Mitigation::kCorrect). Boosted regression trees
// through XGBoost's C API (reg:squarederror, the classifiers' settings); one measurement goes
// through a flat copy of the trees without allocating. The model file is the classifiers' JSON
// envelope with its own format name, so neither kind of file loads as the other.
#pragma once

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "rtls/nlos/classifier.hpp"
#include "rtls/nlos/cross_validation.hpp"

namespace rtls::nlos {

/// Feature vectors (one row each, `features` order) and the range error of each row, m.
struct ErrorSet {
  FeatureList features;
  std::vector<double> x;  ///< row-major
  std::vector<double> y;
  size_t rows() const { return y.size(); }
  std::span<const double> row(size_t i) const { return {x.data() + i * features.size(), features.size()}; }
};

/// Rows with every feature and a finite error; problems as for make_set.
ErrorSet make_error_set(std::span<const ChannelReading> readings, std::span<const double> errors,
                        const FeatureList& features, double power_constant = kDatasetPowerConstant,
                        SetProblems* problems = nullptr);

class RangeErrorModel {
 public:
  virtual ~RangeErrorModel() = default;
  /// features, power_constant and library as a classifier's; kind is kXgboost, classes 0.
  virtual const ModelInfo& info() const = 0;
  /// Predicted error (m, positive: the range reads too long) of one feature vector; no allocation.
  virtual double predict(std::span<const double> features) const = 0;
  /// The same for every row of a set, through the library.
  virtual std::vector<double> predict_batch(const ErrorSet& set) const = 0;
  virtual std::string library_model() const = 0;
};

/// Throws std::invalid_argument for an empty set, std::runtime_error with the library's message.
std::unique_ptr<RangeErrorModel> train_range_error(const ErrorSet& set, const TrainOptions& options = {});

void save_range_error_model(const RangeErrorModel& m, const std::filesystem::path& path,
                            const std::string& trained_on = "");
/// Throws std::runtime_error naming the file and what is wrong (a channel model file included).
std::unique_ptr<RangeErrorModel> load_range_error_model(const std::filesystem::path& path);
std::string range_error_model_to_json(const RangeErrorModel& m, const std::string& trained_on = "");
std::unique_ptr<RangeErrorModel> range_error_model_from_json(const std::string& text,
                                                             const std::string& where);

}  // namespace rtls::nlos
