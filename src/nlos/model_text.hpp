// What the two kinds of model file (model_file.hpp, range_error.hpp) share: reading and writing
// the text, and the fields that tie a model to its data. Private to the nlos layer.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "rtls/nlos/features.hpp"

namespace rtls::nlos::detail {

[[noreturn]] void model_error(const std::string& where, const std::string& what);
/// A regular file of at most 256 MB, whole.
std::string read_model_file(const std::filesystem::path& path);
void write_model_file(const std::filesystem::path& path, const std::string& text);
/// "features": a non-empty list of known names; "power_constant": a number.
FeatureList features_of(const nlohmann::json& j, const std::string& where);
double power_constant_of(const nlohmann::json& j, const std::string& where);
nlohmann::json feature_names(const FeatureList& features);

}  // namespace rtls::nlos::detail
