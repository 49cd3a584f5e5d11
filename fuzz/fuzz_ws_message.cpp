// libFuzzer target: the WebSocket subscription message (serve::parse_subscribe). The first byte picks
// max_tags (0…15, or the server default for 0xFF); the rest is the message text. Invariants:
//   - it never throws, whatever the bytes;
//   - !ok: the error is non-empty, valid UTF-8 and dumpable as JSON, and nothing was kept (no tags);
//   - ok: "all" xor a tag list of at most max_tags ids of 1…255 bytes of valid UTF-8, and the text is
//     a JSON object whose "subscribe" is "*" or exactly that list; a token is reported iff present
//     and equal to the JSON string;
//   - conversely, a JSON object with a well-formed subscription and no bad token is accepted.
#include <string>

#include "fuzz_check.hpp"
#include "json_parse.hpp"
#include "rtls/serve/ws_subscription.hpp"

namespace {

using nlohmann::json;

/// Whether the parsed message is one the server must accept, by the protocol in ws_subscription.hpp.
bool acceptable(const json& j, size_t max_tags) {
  if (!j.is_object() || !j.contains("subscribe")) return false;
  if (j.contains("token") && !j["token"].is_string()) return false;
  const json& s = j["subscribe"];
  if (s.is_string() && s.get_ref<const std::string&>() == "*") return true;
  if (!s.is_array() || s.size() > max_tags) return false;
  for (const auto& t : s)
    if (!t.is_string() || t.get_ref<const std::string&>().empty() ||
        t.get_ref<const std::string&>().size() > 255)
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t max_tags = data[0] == 0xFF ? rtls::serve::kDefaultMaxSubscriptions : data[0] % 16;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const rtls::serve::SubscribeParse r = rtls::serve::parse_subscribe(text, max_tags);
  const json j = rtls::fuzz::parse_json(text);
  if (!r.ok) {
    FUZZ_CHECK(!r.error.empty() && rtls::fuzz::valid_utf8(r.error) && rtls::fuzz::dumpable(r.error));
    FUZZ_CHECK(r.tags.empty() && !r.all);
    FUZZ_CHECK(j.is_discarded() || !acceptable(j, max_tags));
    return 0;
  }
  FUZZ_CHECK(!j.is_discarded() && acceptable(j, max_tags));
  const json& s = j["subscribe"];
  if (r.all) {
    FUZZ_CHECK(r.tags.empty() && s.is_string() && s.get_ref<const std::string&>() == "*");
  } else {
    FUZZ_CHECK(r.tags.size() <= max_tags && s.is_array() && s.size() == r.tags.size());
    for (size_t i = 0; i < r.tags.size(); ++i) {
      const std::string& id = r.tags[i];
      FUZZ_CHECK(!id.empty() && id.size() <= 255 && rtls::fuzz::valid_utf8(id));
      FUZZ_CHECK(s[i].get_ref<const std::string&>() == id);
    }
  }
  FUZZ_CHECK(r.has_token == j.contains("token"));
  if (r.has_token) FUZZ_CHECK(j["token"].get_ref<const std::string&>() == r.token);
  return 0;
}
