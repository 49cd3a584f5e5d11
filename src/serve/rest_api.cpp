// The REST endpoints and /metrics of docs/server.md (the Server's read side).
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"
#include "server_inputs.hpp"

namespace rtls::serve {

using nlohmann::json;

namespace {

HttpResponse json_response(int status, const json& j) { return {status, "application/json", j.dump()}; }
HttpResponse error(int status, const std::string& message) { return json_response(status, json{{"error", message}}); }

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void append_tag(std::string& out, const TagSnapshot& t, const FixContext& base) {
  FixContext c = base;
  c.floor = t.floor;
  c.latency_ms = t.latency_p50 * 1e3;
  append_fix_json(out, t.fix, c);
  // the fix object plus the live fields of the tag: splice them in before its closing brace
  out.pop_back();
  out += fmt::format(",\"last_seen\":{:.3f},\"rate\":{:.3f},\"fixes\":{},\"no_motion\":{},\"lost\":{}}}", t.last_seen,
                     t.rate, t.fixes, t.no_motion ? "true" : "false", t.lost ? "true" : "false");
}

json anchor_json(const AnchorSnapshot& a, double now) {
  return {{"id", a.id},
          {"index", a.index},
          {"x", a.position.x()},
          {"y", a.position.y()},
          {"z", a.position.z()},
          {"floor", a.floor},
          {"last_seen", a.last_seen},
          {"age", a.last_seen > 0 ? json(now - a.last_seen) : json(nullptr)},
          {"measurements", a.measurements},
          {"sync", a.sync}};
}

double number_param(const HttpRequest& r, const char* key, double fallback, bool& ok) {
  const std::string v = query_param(r.query, key);
  if (v.empty()) return fallback;
  try {
    size_t used = 0;
    const double d = std::stod(v, &used);
    if (used == v.size() && std::isfinite(d)) return d;
  } catch (const std::exception&) {
  }
  ok = false;
  return fallback;
}

void decode_json_counts(json& j, const char* name, const DecodeCounts& c) {
  j[name] = {{"messages", c.messages},   {"malformed", c.malformed}, {"unknown_anchor", c.unknown_anchor},
             {"invalid", c.invalid},     {"too_large", c.too_large}, {"first_error", c.first_error}};
}

}  // namespace

HttpResponse Server::handle(const HttpRequest& r) {
  const double now = unix_now();
  const FixContext ctx{config_.site.name, config_.instance, -1, 0.0};
  const bool get = r.method == "GET" || r.method == "HEAD";

  if (r.path == "/api/ingest") {
    if (r.method != "POST") return error(405, "POST JSON lines to /api/ingest");
    if (!r.authorised) return error(401, "unauthorised: give the token as 'Authorization: Bearer <token>'");
    DecodeCounts c;
    ingest_json(r.body, c);
    add_decode(c, 2);
    return json_response(c.rejected() ? 400 : 200,
                         json{{"accepted", c.messages}, {"rejected", c.rejected()}, {"first_error", c.first_error}});
  }
  if (!get) return error(405, "method not allowed");

  if (r.path == "/api/site") {
    json floors = json::array(), zones = json::array();
    for (size_t i = 0; i < config_.site.floors.size(); ++i)
      floors.push_back({{"index", i}, {"name", config_.site.floors[i].name}, {"z", config_.site.floors[i].z}});
    for (const auto& z : config_.site.zones) zones.push_back({{"name", z.name}, {"min", vec_json(z.min)}, {"max", vec_json(z.max)}});
    return json_response(200, json{{"name", config_.site.name},
                                   {"instance", config_.instance},
                                   {"volume", {{"min", vec_json(config_.site.min)}, {"max", vec_json(config_.site.max)}}},
                                   {"floors", floors},
                                   {"zones", zones},
                                   {"alerts",
                                    {{"no_motion_after", config_.alerts.no_motion_after},
                                     {"no_motion_radius", config_.alerts.no_motion_radius},
                                     {"lost_after", config_.alerts.lost_after}}}});
  }
  if (r.path == "/api/anchors") {
    json a = json::array();
    for (const auto& s : state_.anchors(now)) a.push_back(anchor_json(s, now));
    return json_response(200, a);
  }
  if (r.path == "/api/tags") {
    std::string out = "[";
    const auto tags = state_.tags();
    for (size_t i = 0; i < tags.size(); ++i) {
      if (i) out += ',';
      append_tag(out, tags[i], ctx);
    }
    out += ']';
    return {200, "application/json", out};
  }
  if (r.path.starts_with("/api/tags/")) {
    const auto t = state_.tag(r.path.substr(10));
    if (!t) return error(404, fmt::format("unknown tag '{}'", r.path.substr(10)));
    std::string out;
    append_tag(out, *t, ctx);
    return {200, "application/json", out};
  }
  if (r.path == "/api/history") {
    if (!in_->history) return error(404, "no history configured (history.path)");
    bool ok = true;
    const double from = number_param(r, "from", -1e300, ok);
    const double to = number_param(r, "to", 1e300, ok);
    const double limit = number_param(r, "limit", 10000, ok);
    if (!ok || limit < 1 || limit > 1e6) return error(400, "from, to: numbers (s); limit: 1 … 1000000");
    const auto rows = in_->history->query(query_param(r.query, "tag"), from, to, static_cast<int>(limit));
    std::string out = "[";
    for (size_t i = 0; i < rows.size(); ++i) {
      if (i) out += ',';
      FixContext c = ctx;
      c.floor = rows[i].floor;
      append_fix_json(out, rows[i].fix, c);
    }
    out += ']';
    return {200, "application/json", out};
  }
  if (r.path == "/api/alerts") {
    std::string out = "[";
    const auto alerts = state_.active_alerts();
    for (size_t i = 0; i < alerts.size(); ++i) {
      if (i) out += ',';
      out += alert_json(alerts[i], config_.site.name);
    }
    out += ']';
    return {200, "application/json", out};
  }
  const engine::LiveCounters lc = in_->engine ? in_->engine->counters() : engine::LiveCounters{};
  DecodeCounts dc[3];
  {
    std::lock_guard lock(in_->decode_mutex);
    for (int i = 0; i < 3; ++i) dc[i] = in_->decode[i];
  }
  const UdpCounters uc = in_->udp ? in_->udp->counters() : UdpCounters{};
  dc[0] = uc.decode;
  const HistoryCounters hc = in_->history ? in_->history->counters() : HistoryCounters{};
  const MqttCounters mc = in_->mqtt ? in_->mqtt->counters() : MqttCounters{};
  const HttpCounters& http = in_->http->counters();

  if (r.path == "/api/health") {
    json j;
    j["instance"] = config_.instance;
    j["site"] = config_.site.name;
    j["uptime"] = now - started_unix_;
    j["site_time"] = state_.site_time();
    j["anchors"] = json::array();
    for (const auto& s : state_.anchors(now)) j["anchors"].push_back(anchor_json(s, now));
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
    json& c = j["counters"];
    c["fixes"] = published_.load();
    c["shed"] = shed_.load() + lc.shed;
    c["engine"] = {{"submitted", lc.submitted},       {"epochs", lc.epochs},   {"fixes", lc.fixes},
                   {"solve_failed", lc.solve_failed}, {"rejected", lc.rejected}, {"waiting", lc.waiting},
                   {"skipped", lc.skipped},           {"unmatched", lc.unmatched}, {"tags", lc.tags},
                   {"workers", in_->engine ? in_->engine->workers() : 0}};
    c["assembly"] = {{"parts", lc.assembler.parts},       {"measurements", lc.assembler.measurements},
                     {"epochs", lc.assembler.epochs},     {"late", lc.assembler.late},
                     {"duplicate", lc.assembler.duplicate}, {"out_of_order", lc.assembler.out_of_order},
                     {"invalid", lc.assembler.invalid},   {"full", lc.assembler.full},
                     {"complete", lc.assembler.complete}};
    decode_json_counts(c, "udp", dc[0]);
    c["udp"]["enabled"] = in_->udp != nullptr;
    c["udp"]["datagrams"] = uc.datagrams;
    c["udp"]["unrecognised"] = uc.unrecognised;
    c["udp"]["receive_errors"] = uc.receive_errors;
    decode_json_counts(c, "mqtt_ingest", dc[1]);
    decode_json_counts(c, "http_ingest", dc[2]);
    c["history"] = {{"enabled", in_->history != nullptr}, {"queued", hc.queued}, {"committed", hc.committed},
                    {"shed", hc.shed}, {"errors", hc.errors}, {"pruned", hc.pruned}, {"failed", hc.failed},
                    {"thinned", history_thinned_.load()}, {"last_error", hc.last_error}};
    c["mqtt"] = {{"enabled", in_->mqtt != nullptr}, {"connected", in_->mqtt && in_->mqtt->connected()},
                 {"published", mc.published}, {"publish_failed", mc.publish_failed}, {"received", mc.received},
                 {"rejected", mc.rejected}, {"last_error", mc.last_error}};
    c["http"] = {{"requests", http.requests.load()},         {"bad_requests", http.bad_requests.load()},
                 {"too_large", http.too_large.load()},       {"unauthorised", http.unauthorised.load()},
                 {"not_found", http.not_found.load()},       {"ws_connections", http.ws_connections.load()},
                 {"ws_rejected", http.ws_rejected.load()},   {"ws_subscribers", hub_.subscribers()},
                 {"ws_sent", hub_.sent.load()},              {"ws_dropped", hub_.dropped.load()}};
    return json_response(200, j);
  }
  if (r.path == "/metrics") {
    std::string m;
    auto counter = [&](const char* name, const char* help, uint64_t v, const std::string& labels = "") {
      m += fmt::format("# HELP {} {}\n# TYPE {} counter\n{}{} {}\n", name, help, name, name, labels, v);
    };
    auto gauge = [&](const char* name, const char* help, double v) {
      m += fmt::format("# HELP {} {}\n# TYPE {} gauge\n{} {}\n", name, help, name, name, v);
    };
    counter("rtls_fixes_total", "Fixes published", published_.load());
    counter("rtls_shed_total", "Messages shed because a queue was full", shed_.load() + lc.shed);
    counter("rtls_epochs_total", "Epochs handed to the pipelines", lc.epochs);
    counter("rtls_solve_failed_total", "Epochs the one-shot solver could not solve", lc.solve_failed);
    counter("rtls_measurements_late_total", "Measurements dropped as late", lc.assembler.late);
    counter("rtls_measurements_duplicate_total", "Measurements dropped as duplicates", lc.assembler.duplicate);
    m += "# HELP rtls_ingest_rejected_total Ingest messages rejected by the decoders\n"
         "# TYPE rtls_ingest_rejected_total counter\n";
    const char* inputs[3] = {"udp", "mqtt", "http"};
    for (int i = 0; i < 3; ++i) m += fmt::format("rtls_ingest_rejected_total{{input=\"{}\"}} {}\n", inputs[i], dc[i].rejected());
    counter("rtls_history_committed_total", "Fixes committed to the SQLite history", hc.committed);
    counter("rtls_history_shed_total", "Fixes not stored: history queue full", hc.shed);
    counter("rtls_mqtt_published_total", "MQTT messages published", mc.published);
    counter("rtls_mqtt_publish_failed_total", "MQTT publications that failed", mc.publish_failed);
    counter("rtls_udp_datagrams_total", "UDP datagrams received", uc.datagrams);
    counter("rtls_http_requests_total", "HTTP requests", http.requests.load());
    counter("rtls_http_bad_requests_total", "Malformed HTTP requests", http.bad_requests.load());
    counter("rtls_ws_sent_total", "WebSocket messages sent", hub_.sent.load());
    counter("rtls_ws_dropped_total", "WebSocket messages dropped for slow clients", hub_.dropped.load());
    gauge("rtls_tags", "Tags with a fix", static_cast<double>(state_.tags().size()));
    gauge("rtls_ws_subscribers", "WebSocket subscribers", hub_.subscribers());
    latency_.prometheus(m, "rtls_fix_latency_seconds", "From arrival of the last measurement to publication");
    return {200, "text/plain; version=0.0.4", m};
  }
  return error(404, fmt::format("no endpoint {}", r.path));
}

}  // namespace rtls::serve
