#include "rtls/nlos/model_file.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "model_text.hpp"

namespace rtls::nlos {
namespace {

constexpr const char* kFormat = "uwb-rtls channel model";
constexpr int kVersion = 1;
using detail::model_error;

}  // namespace

std::string model_to_json(const Classifier& model, const std::string& trained_on) {
  const ModelInfo& info = model.info();
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["kind"] = model_kind_name(info.kind);
  j["classes"] = info.classes;
  j["features"] = detail::feature_names(info.features);
  j["power_constant"] = info.power_constant;
  if (info.scaling.empty()) {
    j["scaling"] = nullptr;
  } else {
    j["scaling"] = {{"mean", info.scaling.mean}, {"sd", info.scaling.sd}};
  }
  j["library"] = info.library;
  j["trained_on"] = trained_on;
  j["model"] = model.library_model();
  return j.dump(1);
}

std::unique_ptr<Classifier> model_from_json(const std::string& text, const std::string& where) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) model_error(where, "not a JSON object");
  if (j.value("format", "") != kFormat)
    model_error(where, std::string("not a channel model (format must be '") + kFormat + "')");
  if (j.value("version", 0) != kVersion) model_error(where, "unsupported model file version");
  ModelInfo info;
  const auto kind = model_kind_by_name(j.value("kind", ""));
  if (!kind) model_error(where, "unknown model kind '" + j.value("kind", "") + "'");
  info.kind = *kind;
  info.classes = j.value("classes", 0);
  if (info.classes != 2 && info.classes != 3) model_error(where, "classes must be 2 or 3");
  info.features = detail::features_of(j, where);
  info.power_constant = detail::power_constant_of(j, where);
  if (j.contains("scaling") && !j["scaling"].is_null()) {
    const auto& s = j["scaling"];
    if (!s.is_object() || !s.contains("mean") || !s.contains("sd"))
      model_error(where, "scaling needs mean and sd");
    info.scaling.mean = s["mean"].get<std::vector<double>>();
    info.scaling.sd = s["sd"].get<std::vector<double>>();
    if (info.scaling.mean.size() != info.features.size() || info.scaling.sd.size() != info.features.size())
      model_error(where, "scaling has one mean and one sd per feature");
  }
  info.library = j.value("library", "");
  if (!j.contains("model") || !j["model"].is_string()) model_error(where, "model missing");
  try {
    return restore(std::move(info), j["model"].get_ref<const std::string&>());
  } catch (const std::exception& e) {
    model_error(where, e.what());
  }
}

void save_model(const Classifier& model, const std::filesystem::path& path, const std::string& trained_on) {
  detail::write_model_file(path, model_to_json(model, trained_on));
}

std::unique_ptr<Classifier> load_model(const std::filesystem::path& path) {
  return model_from_json(detail::read_model_file(path), path.string());
}

}  // namespace rtls::nlos
