// GET /api/zones, GET / PUT / DELETE /api/zones/<name> and GET /api/events (docs/server.md §Zones).
// Handlers run on the I/O thread; the zone set they change is read by the engine's workers through
// ZoneTracker's snapshots.
#include "zones_api.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "json_dump.hpp"
#include "rtls/serve/server.hpp"
#include "rtls/serve/text.hpp"
#include "rtls/serve/zone_event_store.hpp"
#include "server_inputs.hpp"

namespace rtls::serve {

using nlohmann::json;

namespace {

constexpr int kMaxEventRows = 100000;

// The one place that decides whether a request may change the zones.
bool may_write(const HttpRequest& r) { return r.access == Access::kWrite; }

HttpResponse json_response(int status, const json& j) { return {status, "application/json", dump_json(j)}; }
HttpResponse error(int status, std::string_view message) {
  return {status, "application/json", error_body(message)};
}
HttpResponse field_error(const std::string& field, std::string_view message) {
  return json_response(400, {{"error", fmt::format("{}: {}", field, message)}, {"field", field}});
}

json height(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double number(const json& j, const std::string& field) {
  if (!j.is_number()) throw ZoneError(field, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw ZoneError(field, "expected a finite number");
  return v;
}

// The same fields as the YAML (zone_config.cpp), from a JSON body.
ZoneSpec parse_body(const json& j, const std::string& name) {
  if (!j.is_object()) throw ZoneError("body", "expected a JSON object {\"polygon\": [[x, y], ...], ...}");
  for (const auto& [key, value] : j.items())
    if (key != "name" && key != "polygon" && key != "floor" && key != "z" && key != "dwell" && key != "min" &&
        key != "max")
      throw ZoneError(key, "unknown field (expected one of: name, polygon, floor, z, dwell, min, max)");
  ZoneSpec s;
  s.name = name;
  if (j.contains("name") && (!j["name"].is_string() || j["name"].get<std::string>() != name))
    throw ZoneError("name", "must be the name in the path");
  if (j.contains("min") || j.contains("max")) {
    if (j.contains("polygon") || j.contains("floor") || j.contains("z"))
      throw ZoneError("min", "give min/max or polygon, not both");
    double box[2][3] = {};
    for (int b = 0; b < 2; ++b) {
      const char* key = b ? "max" : "min";
      if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3)
        throw ZoneError(key, "expected [x, y, z]");
      for (size_t k = 0; k < 3; ++k) box[b][k] = number(j[key][k], fmt::format("{}[{}]", key, k));
    }
    if (!(box[1][0] > box[0][0] && box[1][1] > box[0][1] && box[1][2] > box[0][2]))
      throw ZoneError("max", "max must exceed min on every axis");
    s.polygon = {
        {box[0][0], box[0][1]}, {box[1][0], box[0][1]}, {box[1][0], box[1][1]}, {box[0][0], box[1][1]}};
    s.has_z = true;
    s.z_min = box[0][2];
    s.z_max = box[1][2];
  } else {
    if (!j.contains("polygon") || !j["polygon"].is_array())
      throw ZoneError("polygon", "expected a list of vertices [[x, y], ...]");
    const json& p = j["polygon"];
    if (p.size() > kMaxZoneVertices)
      throw ZoneError("polygon", fmt::format("at most {} vertices", kMaxZoneVertices));
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string at = fmt::format("polygon[{}]", i);
      if (!p[i].is_array() || p[i].size() != 2) throw ZoneError(at, "expected a vertex [x, y]");
      s.polygon.push_back({number(p[i][0], at), number(p[i][1], at)});
    }
  }
  if (j.contains("floor") && !j["floor"].is_null()) {
    const json& f = j["floor"];
    s.has_floor = true;
    if (f.is_number_integer() && f.get<int64_t>() >= 0 && f.get<int64_t>() < 1000000) {
      s.floor_index = static_cast<int>(f.get<int64_t>());
    } else if (f.is_string()) {
      s.floor_name = f.get<std::string>();
    } else {
      throw ZoneError("floor", "expected a floor index or name");
    }
  }
  if (j.contains("z") && !j["z"].is_null()) {
    const json& z = j["z"];
    if (!z.is_array() || z.size() != 2) throw ZoneError("z", "expected [zmin, zmax]");
    s.has_z = true;
    s.z_min = number(z[0], "z");
    s.z_max = number(z[1], "z");
  }
  if (j.contains("dwell")) s.dwell = number(j["dwell"], "dwell");
  return s;
}

}  // namespace

json zone_json(const Zone& z, std::span<const Floor> floors) {
  json polygon = json::array();
  Vec2 lo = z.polygon.front(), hi = z.polygon.front();
  for (const Vec2& v : z.polygon) {
    polygon.push_back({v.x(), v.y()});
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const bool floor = z.floor >= 0 && static_cast<size_t>(z.floor) < floors.size();
  return {{"name", z.name},
          {"polygon", polygon},
          {"floor", floor ? json(z.floor) : json(nullptr)},
          {"floor_name", floor ? json(floors[static_cast<size_t>(z.floor)].name) : json(nullptr)},
          {"z", {height(z.bottom()), height(z.top())}},
          {"dwell", z.dwell},
          {"min", {lo.x(), lo.y(), height(z.bottom())}},
          {"max", {hi.x(), hi.y(), height(z.top())}}};
}

json zones_json(std::span<const Zone> zones, std::span<const Floor> floors) {
  json out = json::array();
  for (const Zone& z : zones) out.push_back(zone_json(z, floors));
  return out;
}

HttpResponse Server::api_zones(const HttpRequest&) {
  return json_response(200, zones_json(zones_.zones()->zones, config_.site.floors));
}

HttpResponse Server::api_zone(const HttpRequest& r) {
  const std::string name = percent_decode(std::string_view(r.path).substr(11), false);
  if (r.method == "GET" || r.method == "HEAD") {
    for (const Zone& z : zones_.zones()->zones)
      if (z.name == name) return json_response(200, zone_json(z, config_.site.floors));
    return error(404, fmt::format("unknown zone '{}'", printable(name)));
  }
  if (!may_write(r)) return error(403, "forbidden: changing zones needs the write token");
  if (r.method == "DELETE") {
    std::vector<ZoneEvent> exits;
    if (!zones_.remove(name, state_.site_time(), exits))
      return error(404, fmt::format("unknown zone '{}'", printable(name)));
    publish_zone_events(exits);
    json tags = json::array();
    for (const ZoneEvent& e : exits) tags.push_back(e.tag);
    return json_response(200, {{"deleted", name}, {"exited", tags}});
  }
  const json body = json::parse(r.body, nullptr, false);
  if (body.is_discarded()) return field_error("body", "not valid JSON");
  Zone zone;
  try {
    zone = build_zone(parse_body(body, name), config_.site.floors, config_.site.floor_tolerance);
  } catch (const ZoneError& e) {
    return field_error(e.field(), e.what());
  }
  bool added = false;
  try {
    added = zones_.put(zone);
  } catch (const std::length_error& e) {
    return error(409, e.what());
  }
  return json_response(added ? 201 : 200, zone_json(zone, config_.site.floors));
}

HttpResponse Server::api_events(const HttpRequest& r) {
  if (!in_->zone_events) return error(404, "no history configured (history.path)");
  ZoneEventQuery q;
  q.tag = query_param(r.query, "tag");
  q.zone = query_param(r.query, "zone");
  bool ok = true;
  auto param = [&](const char* key, double fallback) { return number_param(r, key, fallback, ok); };
  q.since = param("since", -1e300);
  q.until = param("until", 1e300);
  const double limit = param("limit", 1000);
  if (!ok || !(limit >= 1 && limit <= kMaxEventRows) || limit != std::floor(limit))
    return error(400, fmt::format("since, until: numbers (s); limit: 1 … {}", kMaxEventRows));
  q.limit = static_cast<int>(limit);
  std::string out = "[";
  const auto rows = in_->zone_events->query(q);
  for (size_t i = 0; i < rows.size(); ++i) {
    if (i) out += ',';
    out += zone_event_json(rows[i].event, config_.site.name, config_.instance);
  }
  out += ']';
  return {200, "application/json", std::move(out)};
}

}  // namespace rtls::serve
