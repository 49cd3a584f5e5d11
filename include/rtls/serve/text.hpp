// Text that came from the network on its way out again: ids are bytes from a datagram or a URL, and
// JSON must be valid UTF-8, so every writer goes through these instead of trusting its input.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace rtls::serve {

/// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points above U+10FFFF).
bool valid_utf8(std::string_view text);

/// Appends a JSON string literal: quotes, backslashes and control characters escaped; every byte
/// that is not part of a well-formed UTF-8 sequence becomes U+FFFD, so the output is always valid
/// JSON whatever the input.
void append_json_string(std::string& out, std::string_view text);

/// A short excerpt for an error message or a log line: at most `max` input bytes, control
/// characters and invalid UTF-8 as \xNN, "…" when cut. Safe to print on a terminal.
std::string printable(std::string_view text, size_t max = 64);

}  // namespace rtls::serve
