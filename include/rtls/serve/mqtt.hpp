// MQTT through libmosquitto: one client per server instance that publishes fixes and alerts and
// subscribes to the ingest topics it owns. Topic layout (docs/server.md §MQTT):
//   rtls/<site>/tags/<tag>/position   fix JSON (publish)
//   rtls/<site>/alerts                alert JSON (publish)
//   rtls/<site>/ingest/<shard>        measurements in, JSON lines; .../<shard>/bin binary (subscribe)
// A gateway publishes a tag's measurements to shard ingest_shard(tag, shard_count); an instance
// subscribes to the shards it owns, so that with several instances on one broker every tag is handled
// by exactly one of them. The client reconnects by itself; publish() while disconnected fails and is
// counted, never blocks.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rtls::serve {

class MqttError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MqttOptions {
  std::string host = "127.0.0.1";
  int port = 1883;
  std::string client_id;           ///< empty = generated
  std::string username, password;  ///< empty = anonymous
  int keepalive = 30;              ///< s
  int qos = 0;
  size_t max_payload = 1 << 20;  ///< larger incoming payloads are rejected and counted (outgoing: refused)
  int reconnect_delay = 1;       ///< s before the first reconnect attempt
  int reconnect_delay_max = 10;  ///< s; the delay doubles up to this
  /// Bytes of publications handed to libmosquitto and not yet written (QoS 0) or acknowledged
  /// (QoS 1, 2). Beyond it publish() sheds and counts: a broker that stops reading must not grow
  /// the server's memory.
  size_t max_outbound = 8u << 20;
  /// s; publications outstanding with no progress for this long mark the broker as stalled (it is
  /// connected but not reading). Reported in counters and health; cleared by the next progress.
  double stall_after = 5.0;
};

struct MqttCounters {
  uint64_t published = 0, publish_failed = 0, received = 0, rejected = 0, connects = 0, disconnects = 0;
  uint64_t connect_failed = 0;    ///< CONNACK refusals (bad credentials, ...) and failed connection attempts
  uint64_t subscribe_failed = 0;  ///< filters the broker refused (granted QoS 0x80) or that could not be sent
  uint64_t handler_failed = 0;    ///< messages whose handler threw (the exception is caught and counted)
  uint64_t publish_shed = 0;      ///< publications refused: max_outbound bytes outstanding
  uint64_t outbound_bytes = 0;    ///< bytes outstanding now
  bool stalled = false;           ///< outstanding and no progress for stall_after s
  std::string last_error;
};

/// Called on the client's network thread.
using MqttHandler = std::function<void(std::string_view topic, std::string_view payload)>;

class MqttClient {
 public:
  /// Starts the network thread and connects asynchronously; MqttError if the options are invalid or
  /// the library cannot start.
  MqttClient(const MqttOptions& options, MqttHandler on_message);
  ~MqttClient();
  MqttClient(const MqttClient&) = delete;
  MqttClient& operator=(const MqttClient&) = delete;

  bool publish(const std::string& topic, std::string_view payload, bool retain = false);
  /// Remembered and re-subscribed after every reconnect. MqttError if the filter is not a valid MQTT filter.
  void subscribe(const std::string& pattern);
  /// Connected, and the broker is reading (not stalled).
  bool connected() const;
  /// Waits until connected (and subscriptions acknowledged); false on timeout.
  bool wait_connected(double timeout_s) const;
  MqttCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Site and tag ids become one topic level each: '%', '/', '+', '#' and NUL are percent-encoded (%25,
/// %2F, %2B, %23, %00), so an id can neither add levels nor act as a wildcard. An empty id becomes "%".
std::string topic_level(std::string_view id);
std::string position_topic(std::string_view site, std::string_view tag);
std::string alerts_topic(std::string_view site);
/// rtls/<site>/tags/<tag>/events: the tag's zone events (docs/server.md §Zones).
std::string zone_events_topic(std::string_view site, std::string_view tag);
/// FNV-1a, 32 bit (offset basis 2166136261, prime 16777619) of the bytes of `text`.
uint32_t fnv1a32(std::string_view text);
/// Shard of a tag: FNV-1a of its id modulo shard_count (stable across machines and versions);
/// std::invalid_argument if shard_count < 1.
int ingest_shard(std::string_view tag, int shard_count);
std::string ingest_topic(std::string_view site, int shard, bool binary);
/// Topic filters of one owned shard: the JSON topic rtls/<site>/ingest/<shard> and the binary one
/// rtls/<site>/ingest/<shard>/bin. Exact filters rather than ".../<shard>/#" (which also matches the
/// bare parent level): an instance then never receives topics it cannot decode, and does not depend on
/// how a broker treats overlapping subscriptions of one client (MQTT 3.1.1 allows duplicates).
std::vector<std::string> ingest_filters(std::string_view site, int shard);

/// The parts of an ingest topic (site as it appears in the topic, i.e. percent-encoded).
struct IngestTopic {
  std::string site;
  int shard = 0;
  bool binary = false;
};
/// nullopt if `topic` is not rtls/<site>/ingest/<shard>[/bin].
std::optional<IngestTopic> parse_ingest_topic(std::string_view topic);

}  // namespace rtls::serve
