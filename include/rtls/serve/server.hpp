// One `rtls serve` instance: the live engine with its inputs (UDP, MQTT, POST /api/ingest, the demo
// simulator, a replayed file) and outputs (WebSocket, MQTT, REST, SQLite history, the web view,
// alerts, metrics). docs/server.md describes the API; this class only wires the parts together.
//
//   inputs ──▶ ingest() ──▶ LiveEngine (workers) ──▶ on_fix() ──▶ LiveState, History, WsHub, MQTT
//
// Threads: one I/O thread runs HTTP, WebSocket, UDP and the alert timer; the engine has its
// workers; MQTT, the history writer and each source have one each.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "rtls/engine/live_engine.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/error_log.hpp"
#include "rtls/serve/http_server.hpp"
#include "rtls/serve/latency.hpp"
#include "rtls/serve/live_state.hpp"
#include "rtls/serve/unsolved_tags.hpp"
#include "rtls/serve/wire.hpp"
#include "rtls/serve/ws_hub.hpp"
#include "rtls/serve/zone_events.hpp"

namespace rtls::serve {

/// Unix time now, s.
double unix_now();

class Server final : public engine::FixSink {
 public:
  /// Builds everything and binds the sockets (errors: ConfigError, HistoryError, std::system_error
  /// with the address). Nothing runs until start().
  explicit Server(ServerConfig config);
  ~Server() override;
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  void start();
  /// Stops inputs first, then drains the engine and commits the history. Idempotent.
  void stop();

  std::string url() const;  ///< http://host:port/ (https:// with TLS)
  unsigned short http_port() const;
  unsigned short udp_port() const;  ///< 0 when UDP ingest is off
  const ServerConfig& config() const { return config_; }
  const Site& site() const { return config_.site; }
  /// What the configuration leaves open (UDP beyond loopback with no allow-list, ...), for the log.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// One-time notices of the running engine (a pipeline whose tags send no diagnostics, …), oldest
  /// first; also printed to stderr as they happen. At most 100 are kept.
  std::vector<std::string> notices() const;

  /// One message in from any input; arrival = engine::monotonic_now() at receipt. false = shed.
  bool ingest(const Epoch& part, bool complete, double arrival);
  /// Decodes and ingests JSON lines / a binary datagram; the counts go into the input's totals.
  void ingest_json(std::string_view text, DecodeCounts& counts);
  void ingest_binary(std::span<const uint8_t> datagram, DecodeCounts& counts);

  void on_fix(const Fix& fix, double arrival) override;
  void on_evicted(const std::string& tag) override;
  void on_unsolved(const std::string& tag, double t, engine::PipelineEvent event, const char* why,
                   int measurements) override;
  /// REST and /metrics (rest_api.cpp, health_api.cpp); never throws for what a client sends.
  HttpResponse handle(const HttpRequest& request);

  /// One line of what the run did (fixes published, epochs not solved and why, rejected input, NLOS
  /// counts), for the end of a replay and the log at stop.
  std::string summary() const;
  /// Waits until the engine has processed everything ingested so far (tests, end of a replay).
  void drain();
  bool replay_finished() const;

 private:
  struct Inputs;
  void add_decode(const DecodeCounts& c, int input);
  /// Into the ring of recent errors (/api/health `errors`) and, rate-limited, the log.
  void note_error(std::string_view kind, std::string_view message);
  void alert_tick();
  HttpResponse api_ingest(const HttpRequest& r);
  HttpResponse api_site(const HttpRequest& r);
  HttpResponse api_anchors(const HttpRequest& r);
  HttpResponse api_tags(const HttpRequest& r);
  HttpResponse api_tag(const HttpRequest& r);
  HttpResponse api_history(const HttpRequest& r);
  HttpResponse api_alerts(const HttpRequest& r);
  HttpResponse api_health(const HttpRequest& r);
  HttpResponse api_metrics(const HttpRequest& r);
  HttpResponse api_zones(const HttpRequest& r);  // zones_api.cpp
  HttpResponse api_zone(const HttpRequest& r);
  HttpResponse api_events(const HttpRequest& r);
  /// To WebSocket subscribers of the tag, MQTT and the history (any thread).
  void publish_zone_events(const std::vector<ZoneEvent>& events);
  HttpResponse api_omlox(const HttpRequest& r);  // omlox_api.cpp: the omlox hub's /v2 subset
  /// To /v2/ws/socket subscribers: the fix as a location update, an enter / exit as a fence event.
  void publish_omlox_location(const Fix& fix, int floor);
  void publish_omlox_fence_event(const ZoneEvent& event);
  struct Snapshot;
  Snapshot snapshot() const;

  ServerConfig config_;
  std::vector<std::string> warnings_;
  mutable std::mutex notices_mutex_;
  std::vector<std::string> notices_;
  double started_unix_ = 0.0;
  LiveState state_;
  ZoneTracker zones_;  // the running zone set (edited over REST) and who is in which zone
  WsHub hub_;
  WsHub omlox_hub_;
  ErrorLog errors_;
  UnsolvedTags unsolved_;  // tags heard without a fix, and why (/api/health `unsolved`)  // /v2/ws/socket
                           // sessions; keyed by omlox stream (omlox_ws.hpp), not by tag
  LatencyHistogram latency_;
  std::atomic<uint64_t> published_{0}, history_thinned_{0};
  std::atomic<uint64_t> api_errors_{0};       // REST calls answered 503 (history unreadable)
  std::atomic<uint64_t> alert_errors_{0};     // alert ticks that threw (caught; the timer goes on)
  std::atomic<uint64_t> restore_skipped_{0};  // history tags not restored (bad id, over max_tags)
  uint64_t alert_ticks_ = 0;                  // I/O thread only
  std::atomic<bool> stopped_{false}, started_{false};
  std::unique_ptr<Inputs> in_;  // last: its threads and sockets go first
};

}  // namespace rtls::serve
