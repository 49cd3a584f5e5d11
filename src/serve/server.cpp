#include "rtls/serve/server.hpp"

#include <fmt/format.h>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <system_error>

#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/log.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/sources.hpp"
#include "rtls/sim/scenario.hpp"
#include "server_inputs.hpp"

namespace rtls::serve {

namespace net = boost::asio;
namespace fs = std::filesystem;

double unix_now() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

namespace {

const char* const kDemoScenario =
#include "rtls/demo_scenario.inc"
    ;

sim::Scenario demo_scenario(const DemoOptions& d) {
  if (d.scenario == "fire-rescue-demo")
    return sim::parse_scenario(kDemoScenario, "fire-rescue-demo (built in)");
  const fs::path p(d.scenario);
  if (fs::exists(p)) return sim::load_scenario(p);
  return sim::load_scenario(sim::resolve_scenario(d.scenario, {fs::path(RTLS_SOURCE_DIR) / "scenarios"}));
}

fs::path default_web_root() {
  if (const char* env = std::getenv("RTLS_WEB_ROOT")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "uwb-rtls" / "web";
    if (fs::exists(installed / "index.html")) return installed;
  }
  return fs::path(RTLS_SOURCE_DIR) / "web";
}

// host:port → endpoint; a name other than an IP address is refused (no DNS in a server's bind).
net::ip::tcp::endpoint parse_endpoint(const std::string& text, const char* what) {
  HostPort hp = split_host_port(text, what, -1, 0);
  if (hp.host == "localhost") hp.host = "127.0.0.1";
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(hp.host, ec);
  if (ec) throw ConfigError(fmt::format("{} '{}': '{}' is not an IP address", what, text, hp.host));
  return {addr, static_cast<unsigned short>(hp.port)};
}

// The demo's site comes from its scenario when the config names no anchors.
ServerConfig prepare(ServerConfig c) {
  if (c.demo && c.site.anchors.empty()) {
    const sim::Scenario s = demo_scenario(c.demo_options);
    c.site.name = s.name == "fire-rescue-demo" ? "fire-rescue" : s.name;
    c.site.min = s.site.min;
    c.site.max = s.site.max;
    c.site.floors.clear();
    for (size_t i = 0; i < s.site.floors.size(); ++i)
      c.site.floors.push_back({fmt::format("{}", i), s.site.floors[i]});
    for (const auto& a : s.anchors) c.site.anchors.add({a.id, a.position, a.antenna_delay});
  }
  if (c.site.anchors.empty()) throw ConfigError("no anchors configured");
  load_pipeline_models(c);
  fit_volume_to_anchors(c.site);
  if (c.web_root.empty()) c.web_root = default_web_root();
  return c;
}

}  // namespace

Server::Server(ServerConfig config)
    : config_(prepare(std::move(config))),
      state_(config_.site, config_.alerts, config_.live.time.max_jump),
      zones_(config_.site.zones, config_.site.zone_exit),
      in_(std::make_unique<Inputs>()) {
  set_log_level(config_.log_level);
  const auto http_ep = parse_endpoint(config_.listen, "server.listen");
  // Beyond loopback the API shows where people are: never without a token.
  if (!http_ep.address().is_loopback() && config_.token.empty())
    throw ConfigError(
        fmt::format("server.listen '{}' is reachable from other hosts: set a token (server.token, "
                    "server.token_file, --token-file or RTLS_TOKEN), or listen on 127.0.0.1",
                    config_.listen));
  if (!http_ep.address().is_loopback() && !config_.tls.enabled())
    warnings_.push_back(
        fmt::format("HTTP on {} is reachable from other hosts without TLS: tokens and positions cross "
                    "the network in clear (set server.tls or --tls-cert/--tls-key)",
                    config_.listen));
  if (config_.georeference.enabled()) {
    try {
      in_->georeference = std::make_unique<Georeference>(config_.georeference);
    } catch (const std::exception& e) {
      throw ConfigError(fmt::format("georeference: {}", e.what()));
    }
  }
  if (config_.history) {
    in_->history = std::make_unique<History>(config_.history_options);
    restore_skipped_ = state_.restore(in_->history->latest(), config_.live.max_tags);
    in_->zone_events = std::make_unique<ZoneEventStore>(
        config_.history_options.path, config_.history_options.retention, config_.history_options.clock);
  }
  engine::LiveOptions live = config_.live;
  live.notice = [this, user = config_.live.notice](const std::string& text) {
    {
      std::lock_guard lock(notices_mutex_);
      if (notices_.size() < 100) notices_.push_back(text);
    }
    std::fprintf(stderr, "rtls serve: note: %s\n", text.c_str());
    if (user) user(text);
  };
  in_->engine = std::make_unique<engine::LiveEngine>(config_.site.anchors, config_.pipelines, live, *this);
  HttpOptions ho;
  ho.max_subscriptions = config_.max_subscriptions;
  ho.max_connections = config_.max_connections;
  ho.max_request_bytes = config_.max_request_bytes;
  ho.token = config_.token;
  ho.read_token = config_.read_token;
  ho.tls = config_.tls;
  ho.omlox_hub = &omlox_hub_;
  ho.georeferenced = in_->georeference != nullptr;
  ho.web_root = config_.web_root;
  try {
    in_->http = std::make_unique<HttpServer>(
        in_->io, http_ep, ho, [this](const HttpRequest& r) { return handle(r); }, hub_);
  } catch (const std::invalid_argument& e) {  // tokens
    throw ConfigError(fmt::format("server: {}", e.what()));
  } catch (const std::system_error&) {  // the address is taken: the caller names it
    throw;
  } catch (const std::runtime_error& e) {  // TLS files
    throw ConfigError(fmt::format("server.tls: {}", e.what()));
  }
  if (!config_.udp.empty()) {
    const auto ep = parse_endpoint(config_.udp, "ingest.udp");
    UdpIngestOptions uo;
    uo.address = ep.address().to_string();
    uo.port = ep.port();
    uo.receive_buffer = config_.udp_receive_buffer;
    uo.allow = config_.udp_allow;
    uo.on_rejected = [this](const std::string& m) { note_error("udp_ingest", m); };
    if (!ep.address().is_loopback() && config_.udp_allow.empty())
      warnings_.push_back(
          fmt::format("UDP ingest on {} accepts datagrams from any host: list the anchors' and "
                      "gateways' networks in ingest.udp_allow",
                      config_.udp));
    in_->udp = std::make_unique<UdpIngest>(in_->io, uo, config_.site.anchors, [this](WireMessage& m) {
      ingest(m.epoch, m.complete, engine::monotonic_now());
    });
    const uint64_t granted = in_->udp->counters().receive_buffer;
    // Linux reports twice the usable size; less than asked means rmem_max capped it.
    if (uo.receive_buffer > 0 && granted < static_cast<uint64_t>(uo.receive_buffer))
      warnings_.push_back(
          fmt::format("UDP receive buffer: asked for {} bytes, the kernel granted {} (raise "
                      "net.core.rmem_max, or run with CAP_NET_ADMIN)",
                      uo.receive_buffer, granted));
  }
  if (config_.mqtt) {
    MqttOptions mo = config_.mqtt_options;
    if (mo.client_id.empty()) mo.client_id = fmt::format("rtls-{}-{}", config_.site.name, config_.instance);
    in_->mqtt = std::make_unique<MqttClient>(mo, [this](std::string_view topic, std::string_view payload) {
      DecodeCounts c;
      if (topic.ends_with("/bin")) {
        ingest_binary({reinterpret_cast<const uint8_t*>(payload.data()), payload.size()}, c);
      } else {
        ingest_json(payload, c);
      }
      add_decode(c, 1);
    });
    if (config_.mqtt_subscribe)
      for (int shard : config_.shards)
        for (const auto& f : ingest_filters(config_.site.name, shard)) in_->mqtt->subscribe(f);
  }
}

Server::~Server() { stop(); }

std::vector<std::string> Server::notices() const {
  std::lock_guard lock(notices_mutex_);
  return notices_;
}

void Server::start() {
  if (started_.exchange(true)) return;
  started_unix_ = unix_now();
  in_->io_thread = std::thread([this] { in_->io.run(); });
  net::post(in_->io, [this] { alert_tick(); });
  auto sink = [this](const Epoch& part, bool complete) {
    return ingest(part, complete, engine::monotonic_now());
  };
  if (config_.demo) {
    SimSourceOptions so;
    so.speed = config_.demo_options.speed;
    so.duration = config_.demo_options.duration;
    so.seed = config_.demo_options.seed;
    so.time_base = std::floor(started_unix_);
    so.outages = config_.demo_outages;
    so.report_sigma = false;
    in_->demo = std::make_unique<SimSource>(demo_scenario(config_.demo_options), so, sink);
  }
  if (!config_.replay.empty())
    in_->replay =
        std::make_unique<ReplaySource>(config_.replay, config_.site.anchors, config_.replay_options, sink);
}

void Server::stop() {
  if (stopped_.exchange(true)) return;
  if (in_->demo) in_->demo->stop();
  if (in_->replay) in_->replay->stop();
  if (in_->http) in_->http->stop();
  if (in_->udp) in_->udp->stop();
  in_->engine->drain();
  in_->final_engine = in_->engine->counters();
  in_->engine.reset();  // joins the workers: no fix after this
  if (in_->history) in_->history->flush();
  if (in_->zone_events) in_->zone_events->flush();
  net::post(in_->io, [this] { in_->alert_timer.cancel(); });
  in_->work.reset();
  in_->io.stop();
  if (in_->io_thread.joinable()) in_->io_thread.join();
  in_->mqtt.reset();
  in_->udp.reset();
  in_->http.reset();
  in_->history.reset();
  in_->zone_events.reset();
}

void Server::drain() {
  if (in_->engine) in_->engine->drain();
}

bool Server::replay_finished() const { return !in_->replay || in_->replay->counters().finished; }

std::string Server::url() const {
  auto ep = parse_endpoint(config_.listen, "server.listen");
  return fmt::format("{}://{}:{}/", config_.tls.enabled() ? "https" : "http", ep.address().to_string(),
                     http_port());
}
unsigned short Server::http_port() const { return in_->http ? in_->http->port() : 0; }
unsigned short Server::udp_port() const { return in_->udp ? in_->udp->port() : 0; }

bool Server::ingest(const Epoch& part, bool complete, double arrival) {
  if (stopped_ || !in_->engine) return false;
  state_.on_measurements(part, unix_now());
  // A refused message is counted once, by the engine (shed: queue full; tag_limit: too many tags).
  return in_->engine->submit(part, complete, arrival);
}

namespace {
struct IngestContext {
  Server* server;
  double arrival;
};
void ingest_message(void* context, WireMessage& m) {
  auto* c = static_cast<IngestContext*>(context);
  c->server->ingest(m.epoch, m.complete, c->arrival);
}
}  // namespace

void Server::ingest_json(std::string_view text, DecodeCounts& counts) {
  IngestContext c{this, engine::monotonic_now()};
  decode_json_lines(text, config_.site.anchors, ingest_message, &c, counts);
}

void Server::ingest_binary(std::span<const uint8_t> datagram, DecodeCounts& counts) {
  IngestContext c{this, engine::monotonic_now()};
  decode_binary(datagram, config_.site.anchors, ingest_message, &c, counts);
}

void Server::add_decode(const DecodeCounts& c, int input) {
  {
    std::lock_guard lock(in_->decode_mutex);
    in_->decode[input].add(c);
  }
  if (c.rejected() > 0) note_error(input == 1 ? "mqtt_ingest" : "http_ingest", c.last_error);
}

void Server::note_error(std::string_view kind, std::string_view message) {
  const std::string line = errors_.note(kind, message, unix_now());
  if (!line.empty()) log_warning("rejected input: " + line);
}

void Server::on_fix(const Fix& fix, double arrival) {
  const int floor = config_.site.floor_of(fix.p.z());
  unsolved_.clear(fix.tag);
  // One per worker thread and reused: its vectors keep their capacity, so a fix without zone events
  // allocates nothing here.
  thread_local ZoneTracker::Update zone_update;
  zones_.on_fix(fix, floor, zone_update);
  const bool mqtt = in_->mqtt && config_.mqtt_publish;
  if (hub_.any() || mqtt) {  // formatted only when someone listens
    FixContext ctx{config_.site.name, config_.instance, floor, (engine::monotonic_now() - arrival) * 1e3,
                   zone_update.inside};
    auto text = std::make_shared<const std::string>(fix_json(fix, ctx));
    if (hub_.any()) hub_.publish(fix.tag, text);
    if (mqtt) in_->mqtt->publish(position_topic(config_.site.name, fix.tag), *text);
  }
  if (omlox_hub_.any()) publish_omlox_location(fix, floor);
  // After the fix that decided them, so that a client has the fix (with its zones) first.
  if (!zone_update.events.empty()) publish_zone_events(zone_update.events);
  const double latency = engine::monotonic_now() - arrival;
  latency_.record(latency);
  const bool due = state_.on_fix(fix, floor, latency, unix_now(), config_.history_interval);
  if (in_->history) {
    if (due) {
      in_->history->push(fix, floor);
    } else {
      history_thinned_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  published_.fetch_add(1, std::memory_order_relaxed);
}

void Server::on_unsolved(const std::string& tag, double t, engine::PipelineEvent event, const char* why,
                         int measurements) {
  unsolved_.on_unsolved(tag, t, engine::pipeline_event_name(event), why != nullptr ? why : "", measurements,
                        unix_now());
}

void Server::on_evicted(const std::string& tag) {
  unsolved_.clear(tag);
  state_.remove(tag);
  zones_.forget(tag);
}

void Server::publish_zone_events(const std::vector<ZoneEvent>& events) {
  for (const ZoneEvent& e : events) {
    auto text = std::make_shared<const std::string>(zone_event_json(e, config_.site.name, config_.instance));
    hub_.publish(e.tag, text);
    if (in_->mqtt && config_.mqtt_publish)
      in_->mqtt->publish(zone_events_topic(config_.site.name, e.tag), *text);
    if (in_->zone_events) in_->zone_events->push(e);
    if (omlox_hub_.any()) publish_omlox_fence_event(e);
  }
}

void Server::alert_tick() {
  try {
    std::vector<ZoneEvent> exits;
    for (const Alert& a : state_.evaluate_alerts()) {
      const std::string text = alert_json(a, config_.site.name);
      hub_.publish("", std::make_shared<const std::string>(text));
      if (in_->mqtt && config_.mqtt_publish) in_->mqtt->publish(alerts_topic(config_.site.name), text);
      // A lost tag is not known to have left its zones: it leaves them saying so (reason "lost").
      if (a.kind == "lost" && a.active) zones_.on_lost(a.tag, a.since, a.t, exits);
    }
    if (!exits.empty()) publish_zone_events(exits);
    // Restored tags that never report again are unknown to the engine's eviction: age them here.
    if (++alert_ticks_ % 4 == 0) state_.remove_older_than(unix_now() - config_.live.tag_timeout);
  } catch (const std::exception&) {
    alert_errors_.fetch_add(1, std::memory_order_relaxed);  // the timer must keep running
  }
  in_->alert_timer.expires_after(std::chrono::milliseconds(250));
  in_->alert_timer.async_wait([this](const boost::system::error_code& ec) {
    if (!ec && !stopped_) alert_tick();
  });
}

}  // namespace rtls::serve
