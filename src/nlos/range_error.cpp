#include "rtls/nlos/range_error.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "model_text.hpp"
#include "xgboost_model.hpp"

namespace rtls::nlos {
namespace {

constexpr const char* kFormat = "uwb-rtls range-error model";
constexpr int kVersion = 1;
using detail::model_error;

}  // namespace

ErrorSet make_error_set(std::span<const ChannelReading> readings, std::span<const double> errors,
                        const FeatureList& features, double power_constant, SetProblems* problems) {
  ErrorSet out;
  out.features = features;
  std::vector<double> row(features.size());
  for (size_t i = 0; i < readings.size() && i < errors.size(); ++i) {
    const auto bad = extract_features(readings[i], features, row, power_constant);
    if (bad || !std::isfinite(errors[i])) {
      if (problems != nullptr && problems->skipped++ == 0)
        problems->first =
            "row " + std::to_string(i + 1) + ": " + (bad ? describe(*bad) : "the error is missing");
      continue;
    }
    out.x.insert(out.x.end(), row.begin(), row.end());
    out.y.push_back(errors[i]);
  }
  return out;
}

std::unique_ptr<RangeErrorModel> train_range_error(const ErrorSet& set, const TrainOptions& options) {
  if (set.rows() == 0) throw std::invalid_argument("no training rows");
  return detail::train_xgboost_error(set, options);
}

std::string range_error_model_to_json(const RangeErrorModel& m, const std::string& trained_on) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["kind"] = "xgb";
  j["features"] = detail::feature_names(m.info().features);
  j["power_constant"] = m.info().power_constant;
  j["library"] = m.info().library;
  j["trained_on"] = trained_on;
  j["model"] = m.library_model();
  return j.dump(1);
}

std::unique_ptr<RangeErrorModel> range_error_model_from_json(const std::string& text,
                                                             const std::string& where) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) model_error(where, "not a JSON object");
  if (j.value("format", "") != kFormat)
    model_error(where, std::string("not a range-error model (format must be '") + kFormat + "')");
  if (j.value("version", 0) != kVersion) model_error(where, "unsupported model file version");
  if (j.value("kind", "") != "xgb") model_error(where, "kind must be xgb");
  ModelInfo info;
  info.kind = ModelKind::kXgboost;
  info.classes = 0;
  info.features = detail::features_of(j, where);
  info.power_constant = detail::power_constant_of(j, where);
  info.library = j.value("library", "");
  if (!j.contains("model") || !j["model"].is_string()) model_error(where, "model missing");
  try {
    return detail::restore_xgboost_error(std::move(info), j["model"].get_ref<const std::string&>());
  } catch (const std::exception& e) {
    model_error(where, e.what());
  }
}

void save_range_error_model(const RangeErrorModel& m, const std::filesystem::path& path,
                            const std::string& trained_on) {
  detail::write_model_file(path, range_error_model_to_json(m, trained_on));
}

std::unique_ptr<RangeErrorModel> load_range_error_model(const std::filesystem::path& path) {
  return range_error_model_from_json(detail::read_model_file(path), path.string());
}

}  // namespace rtls::nlos
