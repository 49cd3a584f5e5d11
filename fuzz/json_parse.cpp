#include "json_parse.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace rtls::fuzz {

nlohmann::json parse_json_or_abort(std::string_view text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "invariant failed: output is not valid JSON (%s):\n%.*s\n", e.what(),
                 static_cast<int>(text.size()), text.data());
    std::abort();
  }
}

nlohmann::json parse_json(std::string_view text) {
  return nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
}

bool dumpable(std::string_view text) {
  try {
    (void)nlohmann::json(std::string(text)).dump();
    return true;
  } catch (const nlohmann::json::exception&) {
    return false;
  }
}

}  // namespace rtls::fuzz
