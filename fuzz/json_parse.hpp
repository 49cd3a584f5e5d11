// Strict JSON parsing for the targets' output checks. It lives in its own translation unit, built
// without coverage instrumentation, so that libFuzzer steers by the code under test and not by the
// checker's own lexer (which would also cost most of the time per input).
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

namespace rtls::fuzz {

/// nlohmann::json::parse (strict: invalid UTF-8 is an error); aborts with the text if it fails.
nlohmann::json parse_json_or_abort(std::string_view text);

/// nlohmann::json::parse without exceptions: a discarded value if the text is not valid JSON.
nlohmann::json parse_json(std::string_view text);

/// Whether nlohmann::json::dump() accepts the string (it throws on invalid UTF-8).
bool dumpable(std::string_view text);

}  // namespace rtls::fuzz
