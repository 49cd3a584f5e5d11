#include "model_text.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rtls::nlos::detail {

constexpr std::uintmax_t kMaxModelBytes = 256u << 20;  // a 100-round forest is a few MB

void model_error(const std::string& where, const std::string& what) {
  throw std::runtime_error(where + ": " + what);
}

std::string read_model_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) model_error(path.string(), "not a readable file");
  if (std::filesystem::file_size(path, ec) > kMaxModelBytes) model_error(path.string(), "larger than 256 MB");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_model_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) model_error(path.string(), "cannot write");
  out << text << "\n";
  if (!out) model_error(path.string(), "write failed");
}

FeatureList features_of(const nlohmann::json& j, const std::string& where) {
  if (!j.contains("features") || !j["features"].is_array() || j["features"].empty())
    model_error(where, "features must be a non-empty list");
  FeatureList out;
  for (const auto& f : j["features"]) {
    const auto feature = f.is_string() ? feature_by_name(f.get<std::string>()) : std::nullopt;
    if (!feature) model_error(where, "unknown feature " + f.dump());
    out.push_back(*feature);
  }
  return out;
}

double power_constant_of(const nlohmann::json& j, const std::string& where) {
  if (!j.contains("power_constant") || !j["power_constant"].is_number())
    model_error(where, "power_constant missing");
  return j["power_constant"].get<double>();
}

nlohmann::json feature_names(const FeatureList& features) {
  nlohmann::json out = nlohmann::json::array();
  for (Feature f : features) out.push_back(feature_name(f));
  return out;
}

}  // namespace rtls::nlos::detail
