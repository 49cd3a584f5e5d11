#include "rtls/nlos/model_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace rtls::nlos {
namespace {

constexpr const char* kFormat = "uwb-rtls channel model";
constexpr int kVersion = 1;
constexpr std::uintmax_t kMaxModelBytes = 256u << 20;  // a 100-round forest is a few MB

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

}  // namespace

std::string model_to_json(const Classifier& model, const std::string& trained_on) {
  const ModelInfo& info = model.info();
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["kind"] = model_kind_name(info.kind);
  j["classes"] = info.classes;
  j["features"] = nlohmann::json::array();
  for (Feature f : info.features) j["features"].push_back(feature_name(f));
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
  if (j.is_discarded() || !j.is_object()) fail(where, "not a JSON object");
  if (j.value("format", "") != kFormat)
    fail(where, std::string("not a channel model (format must be '") + kFormat + "')");
  if (j.value("version", 0) != kVersion) fail(where, "unsupported model file version");
  ModelInfo info;
  const auto kind = model_kind_by_name(j.value("kind", ""));
  if (!kind) fail(where, "unknown model kind '" + j.value("kind", "") + "'");
  info.kind = *kind;
  info.classes = j.value("classes", 0);
  if (info.classes != 2 && info.classes != 3) fail(where, "classes must be 2 or 3");
  if (!j.contains("features") || !j["features"].is_array() || j["features"].empty())
    fail(where, "features must be a non-empty list");
  for (const auto& f : j["features"]) {
    const auto feature = f.is_string() ? feature_by_name(f.get<std::string>()) : std::nullopt;
    if (!feature) fail(where, "unknown feature " + f.dump());
    info.features.push_back(*feature);
  }
  if (!j.contains("power_constant") || !j["power_constant"].is_number())
    fail(where, "power_constant missing");
  info.power_constant = j["power_constant"].get<double>();
  if (j.contains("scaling") && !j["scaling"].is_null()) {
    const auto& s = j["scaling"];
    if (!s.is_object() || !s.contains("mean") || !s.contains("sd")) fail(where, "scaling needs mean and sd");
    info.scaling.mean = s["mean"].get<std::vector<double>>();
    info.scaling.sd = s["sd"].get<std::vector<double>>();
    if (info.scaling.mean.size() != info.features.size() || info.scaling.sd.size() != info.features.size())
      fail(where, "scaling has one mean and one sd per feature");
  }
  info.library = j.value("library", "");
  if (!j.contains("model") || !j["model"].is_string()) fail(where, "model missing");
  try {
    return restore(std::move(info), j["model"].get_ref<const std::string&>());
  } catch (const std::exception& e) {
    fail(where, e.what());
  }
}

void save_model(const Classifier& model, const std::filesystem::path& path, const std::string& trained_on) {
  std::ofstream out(path);
  if (!out) fail(path.string(), "cannot write");
  out << model_to_json(model, trained_on) << "\n";
  if (!out) fail(path.string(), "write failed");
}

std::unique_ptr<Classifier> load_model(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path.string(), "not a readable file");
  if (std::filesystem::file_size(path, ec) > kMaxModelBytes) fail(path.string(), "larger than 256 MB");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return model_from_json(text.str(), path.string());
}

}  // namespace rtls::nlos
