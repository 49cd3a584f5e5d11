// The models of the pipelines' NLOS identification, loaded apart from the configuration parser so
// that parsing (and its fuzzer) needs none of the machine-learning libraries.
#include <fmt/format.h>

#include "rtls/nlos/model_file.hpp"
#include "rtls/nlos/range_error.hpp"
#include "rtls/serve/config.hpp"

namespace rtls::serve {

void load_pipeline_models(ServerConfig& config) {
  for (size_t i = 0; i < config.pipelines.size(); ++i) {
    engine::PipelineNlos& n = config.pipelines[i].nlos;
    const auto fail = [&](const char* key, const std::string& path, const std::exception& e) {
      throw ConfigError(fmt::format("pipelines[{}].nlos.{} ('{}'): {}", i, key, path, e.what()));
    };
    if (!n.model && !n.model_path.empty()) {
      try {
        n.model = nlos::load_model(n.model_path);
      } catch (const std::exception& e) {
        fail("model", n.model_path, e);
      }
    }
    if (!n.bias && !n.bias_path.empty()) {
      try {
        n.bias = nlos::load_range_error_model(n.bias_path);
      } catch (const std::exception& e) {
        fail("bias_model", n.bias_path, e);
      }
    }
    if (n.mitigation.mode == nlos::Mitigation::kCorrect && n.model && !n.bias)
      throw ConfigError(fmt::format("pipelines[{}].nlos.mitigation: correct needs bias_model", i));
  }
}

}  // namespace rtls::serve
