#include "omlox_ws.hpp"

#include <fmt/format.h>

#include <array>

namespace rtls::serve {

using nlohmann::json;

namespace {

int index_of(OmloxTopic topic, OmloxCrs crs) {
  return (topic == OmloxTopic::kFenceEvents ? 2 : 0) + (crs == OmloxCrs::kWgs84 ? 1 : 0);
}

OmloxRequest failed(OmloxRequest r, int code, std::string message) {
  r.error_code = code;
  r.error = std::move(message);
  return r;
}

}  // namespace

// Here rather than in omlox.cpp: the protocol's parser (and its fuzzer) need nothing else of it.
std::optional<OmloxCrs> omlox_crs(std::string_view text) {
  if (text.empty() || text == "local") return OmloxCrs::kLocal;
  if (text == "EPSG:4326" || text == "wgs84" || text == "WGS84") return OmloxCrs::kWgs84;
  return std::nullopt;
}

const char* omlox_topic_name(OmloxTopic topic) {
  return topic == OmloxTopic::kFenceEvents ? "fence_events" : "location_updates";
}

const std::string& omlox_stream(OmloxTopic topic, OmloxCrs crs) {
  static const std::array<std::string, 4> kKeys = {"omlox/location_updates/local",
                                                   "omlox/location_updates/wgs84", "omlox/fence_events/local",
                                                   "omlox/fence_events/wgs84"};
  return kKeys[index_of(topic, crs)];
}

int omlox_subscription_id(OmloxTopic topic, OmloxCrs crs) { return index_of(topic, crs) + 1; }

OmloxRequest parse_omlox_request(std::string_view text, bool georeferenced) {
  OmloxRequest r;
  const json j = json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("event") || !j["event"].is_string())
    return failed(r, kOmloxUnknownEvent, "expected a wrapper object {\"event\": ..., \"topic\": ...}");
  const std::string event = j["event"].get<std::string>();
  if (event == "unsubscribe") {
    r.event = OmloxRequest::kUnsubscribe;
    const auto id = j.find("subscription_id");
    if (id == j.end() || !id->is_number_integer())
      return failed(r, kOmloxUnsubscribeFailed, "unsubscribe: subscription_id (an integer) is required");
    const int64_t n = id->get<int64_t>();
    if (n < 1 || n > 4)
      return failed(r, kOmloxUnsubscribeFailed, fmt::format("unknown subscription_id {}", n));
    r.subscription_id = static_cast<int>(n);
    const OmloxTopic topic = n >= 3 ? OmloxTopic::kFenceEvents : OmloxTopic::kLocationUpdates;
    const OmloxCrs crs = n % 2 == 0 ? OmloxCrs::kWgs84 : OmloxCrs::kLocal;
    r.topic = omlox_topic_name(topic);
    r.stream = omlox_stream(topic, crs);
    return r;
  }
  if (event == "message")
    return failed(r, kOmloxInvalidPayload,
                  "this hub publishes location updates and fence events; it takes none over the WebSocket");
  if (event != "subscribe")
    return failed(r, kOmloxUnknownEvent, fmt::format("unknown event (expected subscribe or unsubscribe)"));
  const auto t = j.find("topic");
  if (t == j.end() || !t->is_string())
    return failed(r, kOmloxUnknownTopic, "subscribe: topic (a string) is required");
  r.topic = t->get<std::string>();
  OmloxTopic topic;
  if (r.topic == "location_updates")
    topic = OmloxTopic::kLocationUpdates;
  else if (r.topic == "fence_events")
    topic = OmloxTopic::kFenceEvents;
  else
    return failed(r, kOmloxUnknownTopic, "unknown topic (served: location_updates, fence_events)");
  OmloxCrs crs = OmloxCrs::kLocal;
  if (const auto p = j.find("params"); p != j.end() && !p->is_null()) {
    if (!p->is_object()) return failed(r, kOmloxSubscriptionFailed, "params: expected an object");
    for (const auto& [key, value] : p->items()) {
      if (key == "crs") {
        const auto c = value.is_string() ? omlox_crs(value.get<std::string>()) : std::nullopt;
        if (!c)
          return failed(r, kOmloxSubscriptionFailed, "params.crs: served are \"local\" and \"EPSG:4326\"");
        crs = *c;
      } else if (key == "token") {
        if (!value.is_string()) return failed(r, kOmloxSubscriptionFailed, "params.token: expected a string");
        r.token = value.get<std::string>();
      } else {
        // A filter this hub does not apply would silently deliver more than asked for.
        return failed(r, kOmloxSubscriptionFailed, "params: only crs and token are supported");
      }
    }
  }
  if (crs == OmloxCrs::kWgs84 && !georeferenced)
    return failed(r, kOmloxSubscriptionFailed,
                  "params.crs EPSG:4326: the site has no georeference (crs local only)");
  r.stream = omlox_stream(topic, crs);
  r.subscription_id = omlox_subscription_id(topic, crs);
  return r;
}

std::string omlox_ws_subscribed(std::string_view topic, int subscription_id) {
  return json{{"event", "subscribed"}, {"topic", topic}, {"subscription_id", subscription_id}}.dump();
}

std::string omlox_ws_unsubscribed(int subscription_id) {
  return json{{"event", "unsubscribed"}, {"subscription_id", subscription_id}}.dump();
}

std::string omlox_ws_error(int code, std::string_view description) {
  return json{{"event", "error"}, {"code", code}, {"description", description}}.dump();
}

std::string omlox_ws_message(OmloxTopic topic, OmloxCrs crs, const json& item) {
  return json{{"event", "message"},
              {"topic", omlox_topic_name(topic)},
              {"subscription_id", omlox_subscription_id(topic, crs)},
              {"payload", json::array({item})}}
      .dump();
}

}  // namespace rtls::serve
