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
  size_t max_payload = 1 << 20;    ///< larger incoming payloads are rejected and counted
};

struct MqttCounters {
  uint64_t published = 0, publish_failed = 0, received = 0, rejected = 0, connects = 0, disconnects = 0;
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
  /// Remembered and re-subscribed after every reconnect.
  void subscribe(const std::string& pattern);
  bool connected() const;
  /// Waits until connected (and subscriptions acknowledged); false on timeout.
  bool wait_connected(double timeout_s) const;
  MqttCounters counters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

std::string position_topic(std::string_view site, std::string_view tag);
std::string alerts_topic(std::string_view site);
/// Shard of a tag: FNV-1a of its id modulo shard_count (stable across machines and versions).
int ingest_shard(std::string_view tag, int shard_count);
std::string ingest_topic(std::string_view site, int shard, bool binary);
/// Topic filter of one owned shard (JSON and binary): rtls/<site>/ingest/<shard>/#  and the bare topic.
std::vector<std::string> ingest_filters(std::string_view site, int shard);

}  // namespace rtls::serve
