// GET /api/health and /metrics: every counter of every part, so that no loss is invisible
// (docs/server.md §Health lists them).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "json_dump.hpp"
#include "rtls/serve/server.hpp"
#include "server_inputs.hpp"

namespace rtls::serve {

using nlohmann::json;

json anchor_json(const AnchorSnapshot& a, double now);  // rest_api.cpp

namespace {

void decode_json_counts(json& j, const char* name, const DecodeCounts& c) {
  j[name] = {{"messages", c.messages},    {"malformed", c.malformed}, {"unknown_anchor", c.unknown_anchor},
             {"invalid", c.invalid},      {"too_large", c.too_large}, {"first_error", c.first_error},
             {"last_error", c.last_error}};
}

json limits_json(const ServerConfig& c) {
  return {{"max_tags", c.live.max_tags},
          {"tag_timeout", c.live.tag_timeout},
          {"max_time_jump", c.live.time.max_jump},
          {"max_subscriptions", c.max_subscriptions},
          {"max_connections", c.max_connections},
          {"max_request_bytes", c.max_request_bytes},
          {"queue", c.live.queue_capacity},
          {"history_max_lag", c.history_options.max_lag},
          {"mqtt_max_outbound", c.mqtt_options.max_outbound}};
}

json engine_json(const engine::LiveCounters& lc, int workers) {
  return {{"submitted", lc.submitted},
          {"epochs", lc.epochs},
          {"fixes", lc.fixes},
          {"solve_failed", lc.solve_failed},
          {"rejected", lc.rejected},
          {"waiting", lc.waiting},
          {"delayed", lc.delayed},
          {"skipped", lc.skipped},
          {"unmatched", lc.unmatched},
          {"tags", lc.tags},
          {"tag_limit", lc.tag_limit},
          {"evicted", lc.evicted},
          {"implausible_time", lc.implausible},
          {"time_reanchored", lc.time_reanchored},
          {"duplicate_epochs", lc.duplicate_epochs},
          {"backwards", lc.backwards},
          {"worker_errors", lc.worker_errors},
          {"workers", workers}};
}

json nlos_json(const engine::NlosCounters& n) {
  return {{"judged", n.judged},
          {"nlos", n.nlos},
          {"mp", n.mp},
          {"down_weighted", n.down_weighted},
          {"excluded", n.excluded},
          {"corrected", n.corrected},
          {"without_diagnostics", n.without_diagnostics},
          {"unreadable", n.unreadable},
          {"first_unreadable", n.first_unreadable},
          {"fixes_mitigated", n.fixes_mitigated}};
}

// What each pipeline runs, NLOS model and mitigation included.
json pipelines_json(std::span<const engine::PipelineSpec> specs) {
  json a = json::array();
  for (const auto& p : specs) {
    json j = {{"name", p.name},
              {"tags", p.tags},
              {"solver", method_name(p.solver)},
              {"filter", !p.filter                              ? "none"
                         : *p.filter == track::FilterKind::kKf  ? "kf"
                         : *p.filter == track::FilterKind::kEkf ? "ekf"
                                                                : "ukf"}};
    if (p.nlos.model) {
      const nlos::ModelInfo& m = p.nlos.model->info();
      j["nlos"] = {{"model", p.nlos.model_path},
                   {"kind", nlos::model_kind_name(m.kind)},
                   {"classes", m.classes},
                   {"library", m.library},
                   {"mitigation", nlos::mitigation_name(p.nlos.mitigation.mode)},
                   {"bias_model", p.nlos.bias != nullptr}};
    } else {
      j["nlos"] = nullptr;
    }
    a.push_back(std::move(j));
  }
  return a;
}

json assembly_json(const engine::AssemblerCounters& a) {
  return {
      {"parts", a.parts},         {"measurements", a.measurements}, {"epochs", a.epochs},   {"late", a.late},
      {"duplicate", a.duplicate}, {"out_of_order", a.out_of_order}, {"invalid", a.invalid}, {"full", a.full},
      {"complete", a.complete}};
}

json mqtt_json(const MqttCounters& mc, bool enabled, bool connected, int qos) {
  return {{"enabled", enabled},
          {"connected", connected},
          {"stalled", mc.stalled},
          {"qos", qos},
          {"published", mc.published},
          {"publish_failed", mc.publish_failed},
          {"publish_shed", mc.publish_shed},
          {"outbound_bytes", mc.outbound_bytes},
          {"received", mc.received},
          {"rejected", mc.rejected},
          {"handler_failed", mc.handler_failed},
          {"last_error", mc.last_error}};
}

json http_json(const HttpCounters& http, const std::string& last_error, const WsHub& hub) {
  return {{"requests", http.requests.load()},
          {"bad_requests", http.bad_requests.load()},
          {"too_large", http.too_large.load()},
          {"unauthorised", http.unauthorised.load()},
          {"forbidden", http.forbidden.load()},
          {"tls_failures", http.tls_failures.load()},
          {"not_found", http.not_found.load()},
          {"handler_errors", http.handler_errors.load()},
          {"accept_errors", http.accept_errors.load()},
          {"connections_refused", http.connections_refused.load()},
          {"last_error", last_error},
          {"ws_connections", http.ws_connections.load()},
          {"ws_rejected", http.ws_rejected.load()},
          {"ws_subscription_limit", http.limit_subscriptions.load()},
          {"ws_subscribers", hub.subscribers()},
          {"ws_sent", hub.sent.load()},
          {"ws_dropped", hub.dropped.load()}};
}

void udp_json(json& c, const DecodeCounts& decode, const UdpCounters& udp, bool enabled) {
  decode_json_counts(c, "udp", decode);
  c["udp"]["enabled"] = enabled;
  c["udp"]["datagrams"] = udp.datagrams;
  c["udp"]["unrecognised"] = udp.unrecognised;
  c["udp"]["receive_errors"] = udp.receive_errors;
  c["udp"]["kernel_drops"] = udp.kernel_drops;
  c["udp"]["denied"] = udp.denied;
  c["udp"]["receive_buffer"] = udp.receive_buffer;
}

}  // namespace

// One consistent read of every part's counters.
struct Server::Snapshot {
  engine::LiveCounters engine;
  DecodeCounts decode[3];  // udp, mqtt, http
  UdpCounters udp;
  HistoryCounters history;
  MqttCounters mqtt;
};

Server::Snapshot Server::snapshot() const {
  Snapshot s;
  s.engine = in_->engine ? in_->engine->counters() : in_->final_engine;
  {
    std::lock_guard lock(in_->decode_mutex);
    for (int i = 0; i < 3; ++i) s.decode[i] = in_->decode[i];
  }
  s.udp = in_->udp ? in_->udp->counters() : UdpCounters{};
  s.decode[0] = s.udp.decode;
  s.history = in_->history ? in_->history->counters() : HistoryCounters{};
  s.mqtt = in_->mqtt ? in_->mqtt->counters() : MqttCounters{};
  return s;
}

std::string Server::summary() const {
  const Snapshot s = snapshot();
  const engine::LiveCounters& e = s.engine;
  uint64_t rejected = 0;
  for (const DecodeCounts& d : s.decode) rejected += d.rejected();
  std::string out = fmt::format(
      "{} fixes published from {} epochs of {} tags; not solved: {} solver failures, {} rejected by "
      "max_residual, {} waiting for a first fix, {} skipped by the tracker; {} input messages rejected, {} "
      "shed",
      published_.load(), e.epochs, e.tags, e.solve_failed, e.rejected, e.waiting, e.skipped, rejected,
      e.shed);
  if (e.nlos.judged + e.nlos.without_diagnostics > 0)
    out +=
        fmt::format("; NLOS: {} links judged ({} NLOS, {} MP), {} down-weighted, {} without diagnostics",
                    e.nlos.judged, e.nlos.nlos, e.nlos.mp, e.nlos.down_weighted, e.nlos.without_diagnostics);
  return out;
}

HttpResponse Server::api_health(const HttpRequest&) {
  const double now = unix_now();
  const Snapshot s = snapshot();
  json j;
  j["instance"] = config_.instance;
  j["site"] = config_.site.name;
  j["uptime"] = now - started_unix_;
  j["site_time"] = state_.site_time();
  j["anchors"] = json::array();
  for (const auto& a : state_.anchors(now)) j["anchors"].push_back(anchor_json(a, now));
  j["tags"] = json::array();
  for (const auto& t : state_.tags())
    j["tags"].push_back({{"id", t.fix.tag},
                         {"rate", t.rate},
                         {"fixes", t.fixes},
                         {"latency_p50_ms", t.latency_p50 * 1e3},
                         {"latency_p99_ms", t.latency_p99 * 1e3},
                         {"last_seen", t.last_seen},
                         {"age", now - t.last_seen},
                         {"floor", t.floor}});
  j["latency"] = {{"p50_ms", latency_.quantile(0.5) * 1e3},
                  {"p99_ms", latency_.quantile(0.99) * 1e3},
                  {"max_ms", latency_.max() * 1e3},
                  {"count", latency_.count()}};
  j["limits"] = limits_json(config_);
  json& c = j["counters"];
  c["fixes"] = published_.load();
  c["shed"] = s.engine.shed;
  c["engine"] = engine_json(s.engine, in_->engine ? in_->engine->workers() : 0);
  c["assembly"] = assembly_json(s.engine.assembler);
  c["nlos"] = nlos_json(s.engine.nlos);
  if (in_->engine) j["pipelines"] = pipelines_json(in_->engine->pipelines());
  j["notices"] = notices();
  // The recent rejected input by kind, newest last: what went wrong, not only how often.
  json errors = json::object();
  for (const ErrorKind& k : errors_.snapshot()) {
    json recent = json::array();
    for (const ErrorRecord& r : k.recent) recent.push_back({{"t", r.t}, {"message", r.message}});
    errors[k.name] = {{"count", k.count}, {"recent", std::move(recent)}};
  }
  j["errors"] = std::move(errors);
  json unsolved = json::array();
  for (const UnsolvedTag& u : unsolved_.worst(100))
    unsolved.push_back({{"id", u.id},
                        {"epochs", u.epochs},
                        {"stage", u.stage},
                        {"reason", u.reason},
                        {"measurements", u.measurements},
                        {"t", u.t},
                        {"last_seen", u.last_seen},
                        {"age", now - u.last_seen}});
  j["unsolved"] = {
      {"count", unsolved_.size()}, {"dropped", unsolved_.dropped()}, {"tags", std::move(unsolved)}};
  udp_json(c, s.decode[0], s.udp, in_->udp != nullptr);
  decode_json_counts(c, "mqtt_ingest", s.decode[1]);
  decode_json_counts(c, "http_ingest", s.decode[2]);
  const HistoryCounters& hc = s.history;
  c["history"] = {{"enabled", in_->history != nullptr},
                  {"queued", hc.queued},
                  {"committed", hc.committed},
                  {"shed", hc.shed},
                  {"shed_lag", hc.shed_lag},
                  {"pending", hc.pending},
                  {"lag", hc.lag},
                  {"errors", hc.errors},
                  {"pruned", hc.pruned},
                  {"failed", hc.failed},
                  {"invalid", hc.invalid},
                  {"thinned", history_thinned_.load()},
                  {"restore_skipped", restore_skipped_.load()},
                  {"api_errors", api_errors_.load()},
                  {"last_error", hc.last_error}};
  const ZoneEventCounters ze = in_->zone_events ? in_->zone_events->counters() : ZoneEventCounters{};
  c["zone_events"] = {{"zones", zones_.zones()->zones.size()},
                      {"queued", ze.queued},
                      {"committed", ze.committed},
                      {"shed", ze.shed},
                      {"errors", ze.errors},
                      {"pruned", ze.pruned},
                      {"last_error", ze.last_error}};
  c["mqtt"] =
      mqtt_json(s.mqtt, in_->mqtt != nullptr, in_->mqtt && in_->mqtt->connected(), config_.mqtt_options.qos);
  c["http"] = http_json(in_->http->counters(), in_->http->last_error(), hub_);
  c["alerts"] = {{"errors", alert_errors_.load()}};
  return {200, "application/json", dump_json(j)};
}

HttpResponse Server::api_metrics(const HttpRequest&) {
  const Snapshot s = snapshot();
  const engine::LiveCounters& lc = s.engine;
  const HttpCounters& http = in_->http->counters();
  std::string m;
  auto counter = [&](const char* name, const char* help, uint64_t v) {
    m += fmt::format("# HELP {} {}\n# TYPE {} counter\n{} {}\n", name, help, name, name, v);
  };
  auto gauge = [&](const char* name, const char* help, double v) {
    m += fmt::format("# HELP {} {}\n# TYPE {} gauge\n{} {}\n", name, help, name, name, v);
  };
  counter("rtls_fixes_total", "Fixes published", published_.load());
  counter("rtls_shed_total", "Messages shed because a queue was full", lc.shed);
  counter("rtls_tag_limit_total", "Messages refused: a new tag while max_tags are held", lc.tag_limit);
  counter("rtls_tags_evicted_total", "Tags forgotten after tag_timeout without a message", lc.evicted);
  counter("rtls_time_implausible_total", "Messages dropped: time jumped beyond max_time_jump",
          lc.implausible);
  counter("rtls_duplicate_epochs_total", "Complete epochs dropped: same time as the tag's last",
          lc.duplicate_epochs);
  counter("rtls_backwards_epochs_total", "Complete epochs dropped: older than the tag's last", lc.backwards);
  counter("rtls_worker_errors_total", "Messages whose processing threw", lc.worker_errors);
  counter("rtls_epochs_total", "Epochs handed to the pipelines", lc.epochs);
  counter("rtls_solve_failed_total", "Epochs the one-shot solver could not solve", lc.solve_failed);
  counter("rtls_nlos_judged_total", "Measurements classified by a pipeline's NLOS model", lc.nlos.judged);
  counter("rtls_nlos_down_weighted_total", "Measurements judged NLOS / MP and down-weighted",
          lc.nlos.down_weighted);
  counter("rtls_nlos_without_diagnostics_total", "Links that came without receive diagnostics",
          lc.nlos.without_diagnostics);
  counter("rtls_nlos_unreadable_total", "Receive diagnostics the model could not use", lc.nlos.unreadable);
  counter("rtls_measurements_late_total", "Measurements dropped as late", lc.assembler.late);
  counter("rtls_measurements_duplicate_total", "Measurements dropped as duplicates", lc.assembler.duplicate);
  m += "# HELP rtls_ingest_rejected_total Ingest messages rejected by the decoders\n"
       "# TYPE rtls_ingest_rejected_total counter\n";
  const char* inputs[3] = {"udp", "mqtt", "http"};
  for (int i = 0; i < 3; ++i)
    m += fmt::format("rtls_ingest_rejected_total{{input=\"{}\"}} {}\n", inputs[i], s.decode[i].rejected());
  counter("rtls_udp_datagrams_total", "UDP datagrams received", s.udp.datagrams);
  counter("rtls_udp_kernel_drops_total", "UDP datagrams the kernel dropped (receive buffer full)",
          s.udp.kernel_drops);
  counter("rtls_udp_denied_total", "UDP datagrams from sources outside ingest.udp_allow", s.udp.denied);
  counter("rtls_history_committed_total", "Fixes committed to the SQLite history", s.history.committed);
  counter("rtls_history_shed_total", "Fixes not stored: history queue full or writer behind", s.history.shed);
  gauge("rtls_history_lag_seconds", "How long the oldest queued history row has waited", s.history.lag);
  counter("rtls_mqtt_published_total", "MQTT messages published", s.mqtt.published);
  counter("rtls_mqtt_publish_failed_total", "MQTT publications that failed", s.mqtt.publish_failed);
  counter("rtls_mqtt_publish_shed_total", "MQTT publications shed: max_outbound outstanding",
          s.mqtt.publish_shed);
  gauge("rtls_mqtt_stalled", "1 while the broker is connected but not reading", s.mqtt.stalled ? 1.0 : 0.0);
  counter("rtls_http_requests_total", "HTTP requests", http.requests.load());
  counter("rtls_http_bad_requests_total", "Malformed HTTP requests", http.bad_requests.load());
  counter("rtls_http_handler_errors_total", "HTTP requests whose handler failed (answered 500)",
          http.handler_errors.load());
  counter("rtls_http_accept_errors_total", "Failed accepts (out of file descriptors, ...)",
          http.accept_errors.load());
  counter("rtls_http_connections_refused_total", "Connections closed at once: max_connections",
          http.connections_refused.load());
  counter("rtls_http_unauthorised_total", "API requests without a valid token (answered 401)",
          http.unauthorised.load());
  counter("rtls_http_forbidden_total", "Writes with the read token (answered 403)", http.forbidden.load());
  counter("rtls_http_tls_failures_total", "Failed TLS handshakes", http.tls_failures.load());
  counter("rtls_ws_sent_total", "WebSocket messages sent", hub_.sent.load());
  counter("rtls_ws_dropped_total", "WebSocket messages dropped for slow clients", hub_.dropped.load());
  gauge("rtls_tags", "Tags with a fix", static_cast<double>(state_.tag_count()));
  gauge("rtls_ws_subscribers", "WebSocket subscribers", hub_.subscribers());
  latency_.prometheus(m, "rtls_fix_latency_seconds", "From arrival of the last measurement to publication");
  return {200, "text/plain; version=0.0.4", m};
}

}  // namespace rtls::serve
