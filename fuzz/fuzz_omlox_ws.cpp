// libFuzzer target: what an omlox™ hub client sends on /v2/ws/socket (serve::parse_omlox_request).
// The first byte's low bit says whether the site is georeferenced; the rest is the message text.
// Invariants:
//   - it never throws, whatever the bytes;
//   - refused: an omlox error code 10000–10005 and a non-empty, valid UTF-8, dumpable description;
//   - accepted subscribe: the text is a JSON object with event "subscribe" and topic
//     location_updates or fence_events; the stream and id agree (1–4); crs EPSG:4326 only when
//     georeferenced; a token is reported iff params.token is present;
//   - accepted unsubscribe: subscription_id 1–4, as in the text;
//   - conversely, {"event":"subscribe","topic":"location_updates"} with nothing else is accepted.
#include <string>

#include "fuzz_check.hpp"
#include "json_parse.hpp"
#include "serve/omlox_ws.hpp"

using nlohmann::json;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rtls::serve;
  if (size == 0) return 0;
  const bool georeferenced = (data[0] & 1) != 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const OmloxRequest r = parse_omlox_request(text, georeferenced);
  const json j = rtls::fuzz::parse_json(text);
  if (r.error_code != 0) {
    FUZZ_CHECK(r.error_code >= kOmloxUnknownEvent && r.error_code <= kOmloxInvalidPayload);
    FUZZ_CHECK(!r.error.empty() && rtls::fuzz::valid_utf8(r.error) && rtls::fuzz::dumpable(r.error));
    const bool minimal = j.is_object() && j.size() == 2 && j.contains("event") && j["event"] == "subscribe" &&
                         j.contains("topic") && j["topic"] == "location_updates";
    FUZZ_CHECK(!minimal);
    return 0;
  }
  FUZZ_CHECK(!j.is_discarded() && j.is_object());
  FUZZ_CHECK(r.subscription_id >= 1 && r.subscription_id <= 4);
  const OmloxTopic topic = r.subscription_id >= 3 ? OmloxTopic::kFenceEvents : OmloxTopic::kLocationUpdates;
  const OmloxCrs crs = r.subscription_id % 2 == 0 ? OmloxCrs::kWgs84 : OmloxCrs::kLocal;
  FUZZ_CHECK(r.stream == omlox_stream(topic, crs));
  FUZZ_CHECK(r.topic == omlox_topic_name(topic));
  if (r.event == OmloxRequest::kUnsubscribe) {
    FUZZ_CHECK(j["event"] == "unsubscribe" && j["subscription_id"] == r.subscription_id);
    return 0;
  }
  FUZZ_CHECK(j["event"] == "subscribe" && j["topic"] == r.topic);
  FUZZ_CHECK(crs == OmloxCrs::kLocal || georeferenced);
  const bool has_token = j.contains("params") && j["params"].is_object() && j["params"].contains("token");
  FUZZ_CHECK(r.token.has_value() == has_token);
  if (has_token) FUZZ_CHECK(j["params"]["token"] == *r.token);
  return 0;
}
