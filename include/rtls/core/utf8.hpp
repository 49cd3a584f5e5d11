// Well-formed UTF-8 (RFC 3629): what ids, messages and JSON text must be. One decoder, shared by the
// io layer's excerpts and the server's JSON writers.
#pragma once

#include <cstddef>
#include <string_view>

namespace rtls {

/// Length (1-4) of the well-formed UTF-8 sequence at the start of `s`, and its code point in `cp`;
/// 0 when `s` is empty or does not start with one (a stray continuation byte, a truncated
/// sequence, an overlong form, a surrogate, or a code point above U+10FFFF).
size_t utf8_sequence(std::string_view s, char32_t& cp);

/// Whether all of `text` is well-formed UTF-8.
bool valid_utf8(std::string_view text);

}  // namespace rtls
