// The parts of a request URL the server reads: percent escapes and query parameters. Pure text
// functions, apart from the HTTP sessions, so that they can be tested and fuzzed on their own.
#pragma once

#include <string>
#include <string_view>

namespace rtls::serve {

/// Value 0-15 of one hexadecimal digit, or -1.
int hex_digit(char c);
/// %XX decoded (a bad escape is kept as it is); '+' is a space in a query, not in a path.
std::string percent_decode(std::string_view s, bool plus_is_space = true);
/// Value of one query parameter (percent-decoded), or "".
std::string query_param(const std::string& query, const std::string& key);

}  // namespace rtls::serve
