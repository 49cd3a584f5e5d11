// Text that came from the network on its way out again: ids are bytes from a datagram or a URL, and
// JSON must be valid UTF-8, so every writer goes through these instead of trusting its input.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "rtls/core/utf8.hpp"

namespace rtls::serve {

using rtls::valid_utf8;  ///< core/utf8.hpp: no overlong forms, surrogates or code points above U+10FFFF

/// Appends a JSON string literal: quotes, backslashes and control characters escaped; every byte
/// that is not part of a well-formed UTF-8 sequence becomes U+FFFD, so the output is always valid
/// JSON whatever the input.
void append_json_string(std::string& out, std::string_view text);

/// Appends a JSON number with `decimals` fixed decimals, `null` when not finite. Beyond 1e15 the
/// decimals mean nothing: it is written in exponent form with all 17 digits instead, so that no
/// number is longer than 24 characters (a fixed 1e308 would be 300 digits, costly to print).
void append_json_fixed(std::string& out, double v, int decimals);

/// A short excerpt for an error message or a log line: at most `max` input bytes, control
/// characters and invalid UTF-8 as \xNN, "…" when cut. Safe to print on a terminal.
std::string printable(std::string_view text, size_t max = 64);

}  // namespace rtls::serve
