// The server's log: one line per event on stderr, "rtls serve: <level>: <text>", at a level set
// by --log-level or server.log_level (trace, debug, info, warning, error, off; default info).
// Written on spdlog; a thin layer so that no public header pulls spdlog in.
#pragma once

#include <string_view>

namespace rtls::serve {

enum class LogLevel { kTrace, kDebug, kInfo, kWarning, kError, kOff };

/// std::invalid_argument naming the level and the valid ones.
LogLevel log_level_from_name(std::string_view name);
void set_log_level(LogLevel level);
LogLevel log_level();

void log_debug(std::string_view text);
void log_info(std::string_view text);
void log_warning(std::string_view text);
void log_error(std::string_view text);

}  // namespace rtls::serve
