// What a WebSocket client may say: {"subscribe": "*"} or {"subscribe": ["tag", ...]}, optionally with
// "token". Parsed apart from the session so that the fuzzer and the tests see exactly what the server
// accepts; never throws, whatever the bytes.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::serve {

/// Tag ids one connection may subscribe to, summed over its messages (server.max_subscriptions).
inline constexpr size_t kDefaultMaxSubscriptions = 1000;

struct SubscribeParse {
  bool ok = false;
  bool all = false;               ///< "*"
  std::vector<std::string> tags;  ///< valid UTF-8 ids of 1…255 bytes, when ok and !all
  bool has_token = false;
  std::string token;
  std::string error;      ///< when !ok: what to tell the client (valid UTF-8)
  bool too_many = false;  ///< refused because the list is longer than max_tags
};

/// At most `max_tags` ids are accepted in one message (a longer list is refused whole).
SubscribeParse parse_subscribe(std::string_view text, size_t max_tags);

}  // namespace rtls::serve
