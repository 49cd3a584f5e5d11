// Apart from log.cpp so that the configuration parser (and its fuzzer) need no spdlog.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <stdexcept>

#include "rtls/serve/log.hpp"

namespace rtls::serve {

LogLevel log_level_from_name(std::string_view name) {
  static constexpr std::array<std::string_view, 6> kNames = {"trace",   "debug", "info",
                                                             "warning", "error", "off"};
  for (size_t i = 0; i < kNames.size(); ++i)
    if (kNames[i] == name) return static_cast<LogLevel>(i);
  if (name == "warn") return LogLevel::kWarning;
  throw std::invalid_argument(
      fmt::format("unknown log level '{}' (expected one of: {})", name, fmt::join(kNames, ", ")));
}

}  // namespace rtls::serve
