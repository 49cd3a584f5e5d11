// Configuration of one `rtls serve` instance, from YAML (reference with every key: docs/server.md
// §Configuration). A bad file throws ConfigError naming the file, the key path and the problem:
//   site.yaml: pipelines[0].filter: unknown value 'ekf2' (expected one of: none, kf, ekf, ukf)
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/engine/live_engine.hpp"
#include "rtls/engine/pipeline.hpp"
#include "rtls/serve/georeference.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/log.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/site.hpp"
#include "rtls/serve/sources.hpp"
#include "rtls/serve/tls.hpp"

namespace rtls::serve {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AlertOptions {
  double no_motion_after = 30.0;  ///< s without moving more than no_motion_radius: "man down"
  double no_motion_radius = 0.5;  ///< m
  double lost_after = 10.0;       ///< s without a fix: lost
};

struct DemoOptions {
  std::string scenario = "fire-rescue-demo";  ///< a built-in scenario name or a file
  double speed = 1.0;                         ///< simulated seconds per wall second
  double duration = 600.0;                    ///< s simulated, then repeated
  uint64_t seed = 1;
};

struct ServerConfig {
  Site site;
  // server
  std::string listen = "127.0.0.1:8080";  ///< host:port of HTTP, REST, WebSocket and the web view
  std::string token;                      ///< write token; empty = no authentication (loopback only)
  std::string read_token;                 ///< may read, not change; needs `token`
  TlsFiles tls;                           ///< empty = plain HTTP
  GeoreferenceSpec georeference;          ///< the site frame on the Earth; none = local only
  LogLevel log_level = LogLevel::kInfo;   ///< server.log_level / --log-level
  size_t max_request_bytes = 1 << 20;
  size_t max_subscriptions = 1000;  ///< tag ids per WebSocket connection
  size_t max_connections = 1000;    ///< open HTTP + WebSocket connections
  std::filesystem::path web_root;   ///< empty = the installed / source web view
  std::string instance = "main";    ///< name in published fixes (several instances, one broker)
  // ingest
  std::string udp;                     ///< host:port for UDP ingest; empty = off
  int udp_receive_buffer = 4 << 20;    ///< bytes (SO_RCVBUF request)
  std::vector<std::string> udp_allow;  ///< source networks allowed to send; empty = any
  engine::LiveOptions live;
  std::vector<engine::PipelineSpec> pipelines;
  // MQTT
  bool mqtt = false;
  MqttOptions mqtt_options;
  bool mqtt_publish = true;
  bool mqtt_subscribe = true;
  int shard_count = 1;
  std::vector<int> shards{0};  ///< ingest shards this instance owns
  // history
  bool history = false;
  HistoryOptions history_options;
  double history_interval = 0.0;  ///< s; store at most one fix per tag per interval (0 = every fix)
  AlertOptions alerts;
  // demo source
  bool demo = false;
  DemoOptions demo_options;
  std::vector<Outage> demo_outages;  ///< silent intervals of the demo (the built-in one silences FF6)
  // replay source
  std::filesystem::path replay;  ///< empty = none
  ReplayOptions replay_options;
};

/// Parses YAML text; relative paths (anchors_file, history.path) are resolved against `base_dir`.
/// "host:port" split and checked; `what` names the option in the error. Without a colon the port is
/// default_port (−1 = required). Ports must lie in [min_port, 65535].
struct HostPort {
  std::string host;
  int port = -1;
};
HostPort split_host_port(const std::string& text, const char* what, int default_port, int min_port);

ServerConfig parse_config(std::string_view yaml, std::string_view file,
                          const std::filesystem::path& base_dir);
ServerConfig load_config(const std::filesystem::path& path);
/// Loads the NLOS models the pipelines name by path (PipelineNlos::model_path, bias_path) and have
/// not loaded yet; the server does it when it is built. ConfigError naming the pipeline and the file.
void load_pipeline_models(ServerConfig& config);
/// The first line of a token file (trailing blanks cut); ConfigError if it is missing, empty or large.
std::string read_token_file(const std::filesystem::path& path);

/// The pipeline of the built-in demo and of a config without `pipelines`: EKF with a CV model on the
/// raw measurements, initialised by the robust one-shot solver.
engine::PipelineSpec default_pipeline();
/// The built-in demo (`rtls serve --demo`): the fire-rescue scenario, GN fixes smoothed by a KF,
/// FF6 silent from 60 s to 90 s of every cycle; no history (the CLI adds one).
ServerConfig demo_config();
/// A site without a volume gets its anchors' bounding box grown by 1 m.
void fit_volume_to_anchors(Site& site);

}  // namespace rtls::serve
