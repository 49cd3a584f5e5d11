#include "rtls/serve/ws_subscription.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "rtls/serve/text.hpp"

namespace rtls::serve {

SubscribeParse parse_subscribe(std::string_view text, size_t max_tags) {
  SubscribeParse r;
  // parse() with exceptions off still reports invalid UTF-8 as a discarded value, never a throw.
  const nlohmann::json j = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("subscribe")) {
    r.error = R"(expected {"subscribe": "*"} or {"subscribe": ["tag", ...]})";
    return r;
  }
  if (const auto t = j.find("token"); t != j.end()) {
    if (!t->is_string()) {
      r.error = "token: expected a string";
      return r;
    }
    r.has_token = true;
    r.token = t->get<std::string>();
  }
  const auto& s = j["subscribe"];
  if (s.is_string() && s.get<std::string>() == "*") {
    r.all = r.ok = true;
    return r;
  }
  if (!s.is_array()) {
    r.error = R"(subscribe: expected "*" or a list of tag ids)";
    return r;
  }
  if (s.size() > max_tags) {
    r.error = fmt::format("subscribe: {} tag ids, at most {} per connection", s.size(), max_tags);
    r.too_many = true;
    return r;
  }
  r.tags.reserve(s.size());
  for (const auto& t : s) {
    if (!t.is_string()) {
      r.error = "subscribe: every tag id must be a string";
      r.tags.clear();
      return r;
    }
    const auto& id = t.get_ref<const std::string&>();
    if (id.empty() || id.size() > 255) {
      r.error = "subscribe: a tag id has 1 to 255 bytes";
      r.tags.clear();
      return r;
    }
    r.tags.push_back(id);
  }
  r.ok = true;
  return r;
}

}  // namespace rtls::serve
