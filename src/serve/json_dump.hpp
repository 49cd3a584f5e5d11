// nlohmann::json::dump throws on a string that is not UTF-8; the server's text comes from the
// network, so its JSON is always dumped with invalid bytes replaced (U+FFFD) instead.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace rtls::serve {

inline std::string dump_json(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace rtls::serve
