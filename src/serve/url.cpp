#include "rtls/serve/url.hpp"

namespace rtls::serve {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      const int h = hex_digit(s[i + 1]);
      const int l = hex_digit(s[i + 2]);
      if (h >= 0 && l >= 0) {
        out += static_cast<char>(h * 16 + l);
        i += 2;
        continue;
      }
    }
    out += s[i] == '+' && plus_is_space ? ' ' : s[i];
  }
  return out;
}

std::string query_param(const std::string& query, const std::string& key) {
  size_t pos = 0;
  while (pos <= query.size()) {
    size_t end = query.find('&', pos);
    if (end == std::string::npos) end = query.size();
    const std::string_view part(query.data() + pos, end - pos);
    const size_t eq = part.find('=');
    if (percent_decode(part.substr(0, eq)) == key)
      return eq == std::string_view::npos ? "" : percent_decode(part.substr(eq + 1));
    pos = end + 1;
  }
  return "";
}

}  // namespace rtls::serve
