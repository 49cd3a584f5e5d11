// rtls serve: the real-time server (docs/server.md). `rtls serve --demo` runs the built-in
// fire-rescue site with simulated firefighters; `--config` a real site; `--replay` a recorded file.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <csignal>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "rtls/nlos/model_file.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"

namespace rtls::cli {
namespace {

struct ServeArgs {
  std::string config, listen, token, token_file, read_token_file, tls_cert, tls_key, replay, format, udp,
      history, instance, mqtt, log_level;
  std::string nlos_model, mitigation = "weight", bias_model;
  bool demo = false, exit_when_done = false;
  double speed = -1.0, window = -1.0, duration = -1.0, lag = -1.0;
  int workers = -1;
};

serve::ServerConfig build_config(const ServeArgs& a) {
  serve::ServerConfig c;
  if (!a.config.empty()) {
    c = serve::load_config(a.config);
  } else if (a.demo) {
    c.demo = true;
  } else if (a.replay.empty()) {
    throw serve::ConfigError("give --config FILE, --demo or --replay FILE (with --config for its anchors)");
  }
  if (a.demo) c.demo = true;
  if (c.demo && a.config.empty()) {
    c = serve::demo_config();
    c.history = true;
    c.history_options.path = "rtls-demo.db";
  }
  if (!a.listen.empty()) c.listen = a.listen;
  // The token is a secret: a file or the environment keep it out of `ps` and shell history.
  if (!a.token.empty() && !a.token_file.empty())
    throw serve::ConfigError("give --token or --token-file, not both");
  if (!a.token_file.empty()) {
    c.token = serve::read_token_file(a.token_file);
  } else if (!a.token.empty()) {
    c.token = a.token;
    std::cerr << "rtls serve: warning: --token is visible to every user in `ps`; prefer --token-file FILE or "
                 "RTLS_TOKEN\n";
  } else if (const char* env = std::getenv("RTLS_TOKEN"); env != nullptr && *env != '\0' && c.token.empty()) {
    c.token = env;
  }
  if (!a.read_token_file.empty()) {
    c.read_token = serve::read_token_file(a.read_token_file);
  } else if (const char* env = std::getenv("RTLS_READ_TOKEN");
             env != nullptr && *env != '\0' && c.read_token.empty()) {
    c.read_token = env;
  }
  if (!c.read_token.empty() && c.token.empty())
    throw serve::ConfigError("a read token needs a write token too (--token-file or RTLS_TOKEN)");
  if (!c.read_token.empty() && c.read_token == c.token)
    throw serve::ConfigError("the read token equals the write token");
  if (a.tls_cert.empty() != a.tls_key.empty())
    throw serve::ConfigError("give --tls-cert and --tls-key together");
  if (!a.tls_cert.empty()) c.tls = {a.tls_cert, a.tls_key};
  if (!a.log_level.empty()) {
    try {
      c.log_level = serve::log_level_from_name(a.log_level);
    } catch (const std::invalid_argument& e) {
      throw serve::ConfigError(std::string("--log-level: ") + e.what());
    }
  }
  if (!a.udp.empty()) c.udp = a.udp;
  if (!a.instance.empty()) c.instance = a.instance;
  if (!a.history.empty()) {
    c.history = a.history != "none";
    c.history_options.path = a.history;
  }
  if (!a.mqtt.empty()) {
    const serve::HostPort hp = serve::split_host_port(a.mqtt, "--mqtt", c.mqtt_options.port, 1);
    c.mqtt = true;
    c.mqtt_options.host = hp.host;
    c.mqtt_options.port = hp.port;
  }
  if (a.workers >= 0) c.live.workers = a.workers;
  if (a.speed >= 0) {
    c.demo_options.speed = a.speed;
    c.replay_options.speed = a.speed;
  }
  if (a.duration > 0) c.demo_options.duration = a.duration;
  if (!a.nlos_model.empty()) {  // every pipeline that names no model of its own
    engine::PipelineNlos n;     // loaded with the server
    n.model_path = a.nlos_model;
    n.bias_path = a.bias_model;
    const auto mode = nlos::mitigation_by_name(a.mitigation);
    if (!mode)
      throw serve::ConfigError("--mitigation must be weight, scale, exclude, correct or none, not '" +
                               a.mitigation + "'");
    n.mitigation.mode = *mode;
    if (*mode == nlos::Mitigation::kCorrect && a.bias_model.empty())
      throw serve::ConfigError("--mitigation correct needs --bias-model (rtls nlos train --target error)");
    for (auto& p : c.pipelines)
      if (p.nlos.model_path.empty() && !p.nlos.model) p.nlos = n;
  }
  if (a.lag >= 0)
    for (auto& p : c.pipelines)
      if (p.filter) p.tracker.smooth_lag = a.lag;
  if (!a.replay.empty()) {
    c.replay = a.replay;
    c.replay_options.format = a.format;
    if (a.window >= 0) c.replay_options.window = a.window;
  }
  return c;
}

int run_serve(const ServeArgs& a) {
  serve::ServerConfig config = build_config(a);
  // Signals are taken by this thread alone (sigtimedwait), so block them before any thread starts.
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);

  serve::Server server(std::move(config));
  for (const auto& w : server.warnings()) std::cerr << "rtls serve: warning: " << w << "\n";
  server.start();
  const auto& c = server.config();
  fmt::print("rtls serve: listening on {}\n", server.url());
  fmt::print("rtls serve: site '{}' ({} anchors, {} floors), instance '{}'{}{}{}\n", c.site.name,
             c.site.anchors.size(), c.site.floors.size(), c.instance,
             c.demo ? ", demo: simulated firefighters" : "",
             c.history ? fmt::format(", history {}", c.history_options.path.string()) : "",
             server.udp_port() ? fmt::format(", UDP ingest on port {}", server.udp_port()) : "");
  // Every input and output in one line, so that a log shows what this instance listens to and
  // writes to (no secrets: tokens are named, never printed).
  std::vector<std::string> in{"HTTP POST /api/ingest"},
      out{fmt::format("REST, WebSocket /ws, omlox /v2 on {}", server.url())};
  if (server.udp_port()) in.push_back(fmt::format("UDP {}", c.udp));
  if (c.mqtt && c.mqtt_subscribe)
    in.push_back(fmt::format("MQTT {}:{} ingest shards [{}] of {}", c.mqtt_options.host, c.mqtt_options.port,
                             fmt::join(c.shards, ","), c.shard_count));
  if (c.mqtt && c.mqtt_publish)
    out.push_back(fmt::format("MQTT {}:{} {}", c.mqtt_options.host, c.mqtt_options.port,
                              fmt::format("rtls/{}/tags/+/position", serve::topic_level(c.site.name))));
  if (!c.replay.empty()) in.push_back(fmt::format("replay {}", c.replay.string()));
  if (c.demo) in.push_back("demo scenario " + c.demo_options.scenario);
  if (c.history) out.push_back(fmt::format("history {}", c.history_options.path.string()));
  fmt::print(
      "rtls serve: inputs: {}; outputs: {}; access: {}{}{}\n", fmt::join(in, ", "), fmt::join(out, ", "),
      c.token.empty()        ? "open (no token)"
      : c.read_token.empty() ? "write token"
                             : "write and read tokens",
      c.tls.enabled() ? ", TLS" : ", no TLS", c.georeference.enabled() ? ", georeferenced (WGS84)" : "");
  for (const auto& p : c.pipelines)
    if (p.nlos.model)
      fmt::print("rtls serve: pipeline '{}': NLOS model {} ({} {}-class), mitigation {}\n", p.name,
                 p.nlos.model_path, nlos::model_kind_name(p.nlos.model->info().kind),
                 p.nlos.model->info().classes, nlos::mitigation_name(p.nlos.mitigation.mode));
  std::fflush(stdout);

  const timespec tick{0, 200'000'000};
  for (;;) {
    const int sig = sigtimedwait(&set, nullptr, &tick);
    if (sig == SIGINT || sig == SIGTERM) break;
    if (a.exit_when_done && !c.replay.empty() && server.replay_finished()) {
      server.drain();
      break;
    }
  }
  server.stop();
  fmt::print("rtls serve: stopped: {}\n", server.summary());
  return 0;
}

}  // namespace

void register_serve(CLI::App& app) {
  auto args = std::make_shared<ServeArgs>();
  auto* cmd = app.add_subcommand("serve",
                                 "Run the real-time server: REST, WebSocket, MQTT, history and the web view");
  cmd->add_option("--config", args->config, "Site configuration (YAML, docs/server.md)");
  cmd->add_flag("--demo", args->demo, "Run the built-in fire-rescue site with simulated firefighters");
  cmd->add_option("--listen", args->listen,
                  "HTTP address host:port (default 127.0.0.1:8080; port 0 = any free)");
  cmd->add_option(
      "--token", args->token,
      "Token required for the API and WebSocket (visible in ps: prefer --token-file or RTLS_TOKEN)");
  cmd->add_option("--token-file", args->token_file, "File whose first line is the (write) token");
  cmd->add_option("--read-token-file", args->read_token_file,
                  "File whose first line is a read-only token (or RTLS_READ_TOKEN; needs a write token)");
  cmd->add_option("--tls-cert", args->tls_cert, "PEM certificate chain: serve HTTPS and WSS only");
  cmd->add_option("--tls-key", args->tls_key, "PEM private key of --tls-cert");
  cmd->add_option("--log-level", args->log_level,
                  "trace, debug, info (default), warning, error or off; rejected input is logged at warning");
  cmd->add_option("--udp", args->udp, "UDP ingest address host:port (JSON lines or binary)");
  cmd->add_option("--mqtt", args->mqtt, "MQTT broker host:port (publish fixes, subscribe to ingest)");
  cmd->add_option("--history", args->history,
                  "SQLite history file ('none' = off; demo default rtls-demo.db)");
  cmd->add_option("--instance", args->instance, "Instance name in published fixes");
  cmd->add_option("--workers", args->workers, "Engine worker threads (0 = one per core)");
  cmd->add_option("--replay", args->replay, "Replay a recorded measurement file (any rtls solve format)");
  cmd->add_option("--format", args->format, "Format of the replayed file (default: from its header)");
  cmd->add_option("--window", args->window, "Epoch grouping window of the replayed file, s");
  cmd->add_option("--speed", args->speed,
                  "Replay / demo speed: recorded s per wall s (0 = as fast as possible)");
  cmd->add_option("--duration", args->duration, "Demo: simulated seconds per cycle (default 600)");
  cmd->add_option("--nlos-model", args->nlos_model,
                  "Channel model (rtls nlos train) for every pipeline that names none: NLOS identification "
                  "from the receive diagnostics that come with the measurements");
  cmd->add_option("--mitigation", args->mitigation,
                  "With --nlos-model: weight (default), scale, exclude, "
                  "correct or none");
  cmd->add_option("--bias-model", args->bias_model,
                  "correct: range-error model (rtls nlos train --target error)");
  cmd->add_option("--lag", args->lag,
                  "Fixed-lag smoothing of every tracking pipeline, s: fixes are published this late, "
                  "smoothed (overrides smooth_lag of the config; 0 = off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--exit-when-done", args->exit_when_done, "Stop when the replay has been played out");
  cmd->callback([args] {
    try {
      exit_code() = run_serve(*args);
    } catch (const std::exception& e) {
      std::cerr << "rtls serve: error: " << e.what() << "\n";
      exit_code() = 2;
    }
  });
}

}  // namespace rtls::cli
