#include "rtls/serve/text.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <iterator>

namespace rtls::serve {
namespace {

size_t sequence_at(std::string_view text, size_t i) {
  char32_t cp = 0;
  return utf8_sequence(text.substr(i), cp);
}

}  // namespace

void append_json_string(std::string& out, std::string_view text) {
  out += '"';
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const size_t n = sequence_at(text, i);
    if (n == 0) {
      out += "\\ufffd";
      ++i;
      continue;
    }
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      fmt::format_to(std::back_inserter(out), "\\u{:04x}", c);
    } else {
      out.append(text.substr(i, n));
    }
    i += n;
  }
  out += '"';
}

void append_json_fixed(std::string& out, double v, int decimals) {
  if (!std::isfinite(v)) {
    out += "null";
  } else if (std::fabs(v) < 1e15) {
    fmt::format_to(std::back_inserter(out), "{:.{}f}", v, decimals);
  } else {
    fmt::format_to(std::back_inserter(out), "{:.17g}", v);
  }
}

std::string printable(std::string_view text, size_t max) {
  std::string out;
  const size_t end = std::min(text.size(), max);
  for (size_t i = 0; i < end;) {
    const auto c = static_cast<unsigned char>(text[i]);
    const size_t n = sequence_at(text, i);
    if (n == 0 || c < 0x20 || c == 0x7f || c == '\\' || i + n > end) {
      if (c == '\\') {
        out += "\\\\";
      } else {
        fmt::format_to(std::back_inserter(out), "\\x{:02x}", c);
      }
      ++i;
      continue;
    }
    out.append(text.substr(i, n));
    i += n;
  }
  if (text.size() > max) out += "…";
  return out;
}

}  // namespace rtls::serve
