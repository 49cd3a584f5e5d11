// The REST endpoints of docs/server.md (the Server's read side), as one route table. Every handler
// runs inside Server::handle's guard: an exception becomes a counted 500 instead of ending the process.
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "json_dump.hpp"
#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/history.hpp"
#include "rtls/serve/server.hpp"
#include "server_inputs.hpp"
#include "zones_api.hpp"

namespace rtls::serve {

using nlohmann::json;

namespace {

constexpr int kMaxHistoryRows = 100000;

HttpResponse json_response(int status, const json& j) { return {status, "application/json", dump_json(j)}; }
HttpResponse error(int status, std::string_view message) {
  return {status, "application/json", error_body(message)};
}

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void append_tag(std::string& out, const TagSnapshot& t, const FixContext& base, const ZoneTracker& zones) {
  FixContext c = base;
  c.floor = t.floor;
  const std::vector<std::string> in = zones.zones_of(t.fix.tag);
  const std::vector<std::string_view> names(in.begin(), in.end());
  c.zones = names;
  c.latency_ms = t.latency_p50 * 1e3;
  append_fix_json(out, t.fix, c);
  // the fix object plus the live fields of the tag: splice them in before its closing brace
  out.pop_back();
  out += fmt::format(",\"last_seen\":{:.3f},\"rate\":{:.3f},\"fixes\":{},\"no_motion\":{},\"lost\":{}}}",
                     t.last_seen, t.rate, t.fixes, t.no_motion ? "true" : "false", t.lost ? "true" : "false");
}

}  // namespace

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

HttpResponse Server::handle(const HttpRequest& r) {
  enum class Verbs { kRead, kPost, kEdit };  ///< GET/HEAD; POST (a write); also PUT and DELETE
  struct Route {
    std::string_view path;
    bool prefix;  ///< path is a prefix: /api/tags/<id>
    Verbs verbs;
    HttpResponse (Server::*serve)(const HttpRequest&);
  };
  static constexpr std::array<Route, 12> kRoutes{{
      {"/api/ingest", false, Verbs::kPost, &Server::api_ingest},
      {"/api/site", false, Verbs::kRead, &Server::api_site},
      {"/api/anchors", false, Verbs::kRead, &Server::api_anchors},
      {"/api/tags", false, Verbs::kRead, &Server::api_tags},
      {"/api/tags/", true, Verbs::kRead, &Server::api_tag},
      {"/api/history", false, Verbs::kRead, &Server::api_history},
      {"/api/alerts", false, Verbs::kRead, &Server::api_alerts},
      {"/api/zones", false, Verbs::kRead, &Server::api_zones},
      {"/api/zones/", true, Verbs::kEdit, &Server::api_zone},
      {"/api/events", false, Verbs::kRead, &Server::api_events},
      {"/api/health", false, Verbs::kRead, &Server::api_health},
      {"/metrics", false, Verbs::kRead, &Server::api_metrics},
  }};
  // With a token configured every API call needs one: positions of people are not public, and an
  // unknown path answers 401 too rather than tell what exists. Only the view's own files (no data in
  // them) are served without. Reads take the read or the write token; changes only the write token.
  if (r.access == Access::kNone)
    return error(401, r.token_in_url ? "unauthorised: a token in the URL is ignored (URLs end up in logs and "
                                       "browser history); send 'Authorization: Bearer <token>'"
                                     : "unauthorised: give the token as 'Authorization: Bearer <token>'");
  if (r.access != Access::kWrite && r.method != "GET" && r.method != "HEAD")
    return error(403, "forbidden: the read token may not change anything; this needs the write token");
  if (r.path.starts_with("/v2/")) return api_omlox(r);
  for (const Route& route : kRoutes) {
    if (route.prefix ? !r.path.starts_with(route.path) : r.path != route.path) continue;
    const bool get = r.method == "GET" || r.method == "HEAD";
    const bool edit = route.verbs == Verbs::kEdit && (r.method == "PUT" || r.method == "DELETE");
    if (route.verbs == Verbs::kPost ? r.method != "POST" : !(get || edit))
      return error(405, route.verbs == Verbs::kPost   ? "POST JSON lines to /api/ingest"
                        : route.verbs == Verbs::kEdit ? "GET, PUT or DELETE"
                                                      : "method not allowed");
    try {
      return (this->*route.serve)(r);
    } catch (const HistoryError& e) {
      api_errors_.fetch_add(1, std::memory_order_relaxed);
      return error(503, fmt::format("history unavailable: {}", e.what()));
    }
  }
  return error(404, fmt::format("no endpoint {}", printable(r.path)));
}

HttpResponse Server::api_ingest(const HttpRequest& r) {
  DecodeCounts c;
  ingest_json(r.body, c);
  add_decode(c, 2);
  std::string out =
      fmt::format("{{\"accepted\":{},\"rejected\":{},\"first_error\":", c.messages, c.rejected());
  append_json_string(out, c.first_error);
  out += ",\"last_error\":";
  append_json_string(out, c.last_error);
  out += '}';
  // Partly accepted is not a bad request: what was accepted is solved, and the body says what was not.
  // 400 only when lines came and none was usable.
  return {c.rejected() > 0 && c.messages == 0 ? 400 : 200, "application/json", std::move(out)};
}

HttpResponse Server::api_site(const HttpRequest&) {
  json floors = json::array();
  for (size_t i = 0; i < config_.site.floors.size(); ++i)
    floors.push_back({{"index", i}, {"name", config_.site.floors[i].name}, {"z", config_.site.floors[i].z}});
  const json zones = zones_json(zones_.zones()->zones, config_.site.floors);
  json geo = nullptr;
  if (in_->georeference) {
    const GeoreferenceSpec& g = config_.georeference;
    const Geodetic o = in_->georeference->to_wgs84(Vec3::Zero());
    geo = {{"kind", g.kind == GeoreferenceSpec::Kind::kProjected ? "projected" : "topocentric"},
           {"x_bearing", g.x_bearing},
           {"origin_wgs84", {o.lon, o.lat, o.height}}};
    if (g.kind == GeoreferenceSpec::Kind::kProjected) {
      geo["crs"] = g.crs;
      geo["origin"] = vec_json(g.origin);
    }
  }
  return json_response(
      200, json{{"name", config_.site.name},
                {"georeference", geo},
                {"instance", config_.instance},
                {"volume", {{"min", vec_json(config_.site.min)}, {"max", vec_json(config_.site.max)}}},
                {"floors", floors},
                {"zones", zones},
                {"alerts",
                 {{"no_motion_after", config_.alerts.no_motion_after},
                  {"no_motion_radius", config_.alerts.no_motion_radius},
                  {"lost_after", config_.alerts.lost_after}}}});
}

HttpResponse Server::api_anchors(const HttpRequest&) {
  const double now = unix_now();
  json a = json::array();
  for (const auto& s : state_.anchors(now)) a.push_back(anchor_json(s, now));
  return json_response(200, a);
}

HttpResponse Server::api_tags(const HttpRequest&) {
  const FixContext ctx{config_.site.name, config_.instance, -1, 0.0};
  std::string out = "[";
  const auto tags = state_.tags();
  for (size_t i = 0; i < tags.size(); ++i) {
    if (i) out += ',';
    append_tag(out, tags[i], ctx, zones_);
  }
  out += ']';
  return {200, "application/json", out};
}

HttpResponse Server::api_tag(const HttpRequest& r) {
  const FixContext ctx{config_.site.name, config_.instance, -1, 0.0};
  const std::string id = percent_decode(std::string_view(r.path).substr(10), false);
  const auto t = state_.tag(id);
  if (!t) return error(404, fmt::format("unknown tag '{}'", printable(id)));
  std::string out;
  append_tag(out, *t, ctx, zones_);
  return {200, "application/json", out};
}

HttpResponse Server::api_history(const HttpRequest& r) {
  if (!in_->history) return error(404, "no history configured (history.path)");
  bool ok = true;
  const double from = number_param(r, "from", -1e300, ok);
  const double to = number_param(r, "to", 1e300, ok);
  const double limit = number_param(r, "limit", 10000, ok);
  // Rows are held in memory twice (rows, then the JSON): 100 000 is ~50 MB, and a bigger read is
  // paged with from/to rather than one answer that could take the server's memory.
  if (!ok || limit < 1 || limit > kMaxHistoryRows)
    return error(400, fmt::format("from, to: numbers (s); limit: 1 … {}", kMaxHistoryRows));
  const FixContext ctx{config_.site.name, config_.instance, -1, 0.0};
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

HttpResponse Server::api_alerts(const HttpRequest&) {
  std::string out = "[";
  const auto alerts = state_.active_alerts();
  for (size_t i = 0; i < alerts.size(); ++i) {
    if (i) out += ',';
    out += alert_json(alerts[i], config_.site.name);
  }
  out += ']';
  return {200, "application/json", out};
}

}  // namespace rtls::serve
