// Model files: JSON with what the model needs to meet its data (kind, classes, features in order,
// the power constant A, scaling, the library and its version) and the library's own serialisation
// of the model. docs/nlos.md shows one. Loading checks everything it can: a file of another
// format, a feature the model's library does not read, a class count that is not 2 or 3.
//   {"format": "uwb-rtls channel model", "version": 1, "kind": "xgb", "classes": 3,
//    "features": ["dist", …], "power_constant": 121.74, "scaling": null | {"mean": […], "sd": […]},
//    "library": "xgboost 1.7.4", "trained_on": "…", "model": "<the library's text>"}
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "rtls/nlos/classifier.hpp"

namespace rtls::nlos {

/// Writes the model; trained_on is free text (the training file and its row count). Throws
/// std::runtime_error if the file cannot be written.
void save_model(const Classifier& model, const std::filesystem::path& path,
                const std::string& trained_on = "");

/// Reads a model file; throws std::runtime_error naming the file and what is wrong with it.
std::unique_ptr<Classifier> load_model(const std::filesystem::path& path);

/// The same from and to text (the server keeps models in its configuration directory).
std::string model_to_json(const Classifier& model, const std::string& trained_on = "");
std::unique_ptr<Classifier> model_from_json(const std::string& text, const std::string& where);

}  // namespace rtls::nlos
