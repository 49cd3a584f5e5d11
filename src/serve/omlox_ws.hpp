// The omlox™ hub WebSocket protocol of /v2/ws/socket (docs/server.md §omlox): parsing what a client
// sends and the wrapper objects sent back. Topics served: location_updates and fence_events, each
// with params.crs "local" (default) or "EPSG:4326". A stream is one (topic, crs): its subscription_id
// is fixed (1–4), so that the server renders each message once for all of its subscribers.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "omlox.hpp"

namespace rtls::serve {

// Error codes of the omlox hub WebSocket error object.
inline constexpr int kOmloxUnknownEvent = 10000;
inline constexpr int kOmloxUnknownTopic = 10001;
inline constexpr int kOmloxSubscriptionFailed = 10002;
inline constexpr int kOmloxUnsubscribeFailed = 10003;
inline constexpr int kOmloxNotAuthorized = 10004;
inline constexpr int kOmloxInvalidPayload = 10005;

enum class OmloxTopic { kLocationUpdates, kFenceEvents };

/// The stream key a session subscribes to and the server publishes under ("omlox/location_updates/local").
const std::string& omlox_stream(OmloxTopic topic, OmloxCrs crs);
int omlox_subscription_id(OmloxTopic topic, OmloxCrs crs);
const char* omlox_topic_name(OmloxTopic topic);

struct OmloxRequest {
  enum Event { kSubscribe, kUnsubscribe };
  Event event = kSubscribe;
  std::string topic;  ///< as named by the client
  std::string stream;
  int subscription_id = 0;
  std::optional<std::string> token;  ///< params.token
  int error_code = 0;                ///< 0 = valid
  std::string error;
};

/// `georeferenced`: whether crs EPSG:4326 can be served.
OmloxRequest parse_omlox_request(std::string_view text, bool georeferenced);

std::string omlox_ws_subscribed(std::string_view topic, int subscription_id);
std::string omlox_ws_unsubscribed(int subscription_id);
std::string omlox_ws_error(int code, std::string_view description);
/// {"event":"message","topic","subscription_id","payload":[item]}
std::string omlox_ws_message(OmloxTopic topic, OmloxCrs crs, const nlohmann::json& item);

}  // namespace rtls::serve
