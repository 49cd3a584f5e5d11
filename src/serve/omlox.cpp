#include "omlox.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <array>
#include <cmath>
#include <stdexcept>

#include "rtls/serve/history_export.hpp"

namespace rtls::serve {

using nlohmann::json;

namespace {

// The uwb-rtls namespace of the version-5 UUIDs (a random version-4 UUID, fixed once).
constexpr std::array<unsigned char, 16> kNamespace = {0x6f, 0x1c, 0x52, 0x9e, 0x3b, 0x7d, 0x4a, 0x0f,
                                                      0x9c, 0x61, 0x2e, 0xd4, 0x85, 0x17, 0xa3, 0xb0};

constexpr double kUnixTimeAfter = 978307200.0;  // 2001-01-01: below it, t is a simulation's own clock

double timestamp_of(double t, double wall) { return t > kUnixTimeAfter ? t : wall; }

json point(const OmloxContext& ctx, const Vec3& p, double floor_z, OmloxCrs crs) {
  if (crs == OmloxCrs::kWgs84) {
    if (ctx.georeference == nullptr) throw std::invalid_argument("no georeference configured");
    const Geodetic g = ctx.georeference->to_wgs84(p);
    return {{"type", "Point"}, {"coordinates", {g.lon, g.lat, g.height}}};
  }
  return {{"type", "Point"}, {"coordinates", {p.x(), p.y(), p.z() - floor_z}}};
}

double floor_z(const Site& site, int floor) {
  return floor >= 0 && floor < static_cast<int>(site.floors.size()) ? site.floors[floor].z : 0.0;
}

const char* crs_name(OmloxCrs crs) { return crs == OmloxCrs::kWgs84 ? "EPSG:4326" : "local"; }

}  // namespace

std::string omlox_uuid(std::string_view kind, std::string_view name) {
  std::string data(reinterpret_cast<const char*>(kNamespace.data()), kNamespace.size());
  data.append(kind);
  data += ':';
  data.append(name);
  std::array<unsigned char, EVP_MAX_MD_SIZE> d{};
  unsigned int n = 0;
  if (EVP_Digest(data.data(), data.size(), d.data(), &n, EVP_sha1(), nullptr) != 1 || n < 16)
    throw std::runtime_error("SHA-1 failed (OpenSSL)");
  d[6] = static_cast<unsigned char>((d[6] & 0x0f) | 0x50);  // version 5
  d[8] = static_cast<unsigned char>((d[8] & 0x3f) | 0x80);  // RFC 4122 variant
  std::string out;
  for (int i = 0; i < 16; ++i) {
    if (i == 4 || i == 6 || i == 8 || i == 10) out += '-';
    out += fmt::format("{:02x}", d[i]);
  }
  return out;
}

json omlox_location(const OmloxContext& ctx, const Fix& fix, int floor, double wall, OmloxCrs crs) {
  json j = {{"position", point(ctx, fix.p, floor_z(ctx.site, floor), crs)},
            {"source", ctx.site.name},
            {"provider_type", "uwb"},
            {"provider_id", fix.tag},
            {"trackables", {omlox_uuid("trackable", fix.tag)}},
            {"timestamp_generated", format_utc(timestamp_of(fix.t, wall))},
            {"timestamp_sent", format_utc(wall)},
            {"crs", crs_name(crs)},
            {"elevation_ref", crs == OmloxCrs::kWgs84 ? "wgs84" : "floor"}};
  // Horizontal accuracy as omlox asks for it, one number in metres: the 2-D RMS error
  // sqrt(σx² + σy²) of the fix's covariance (about the 63–68 % radius).
  const double h = std::sqrt(fix.cov(0, 0) + fix.cov(1, 1));
  if (std::isfinite(h)) j["accuracy"] = h;
  if (floor >= 0) j["floor"] = floor;
  json props = {{"instance", ctx.instance},
                {"method", method_name(fix.method)},
                {"flags", fix.flags},
                {"site_position", {fix.p.x(), fix.p.y(), fix.p.z()}}};
  if (fix.cov.allFinite()) {
    props["cov"] = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = r; c < 3; ++c) props["cov"].push_back(fix.cov(r, c));
  }
  j["properties"] = std::move(props);
  return j;
}

json omlox_provider(std::string_view tag) { return {{"id", tag}, {"type", "uwb"}, {"name", tag}}; }

json omlox_trackable(std::string_view tag) {
  return {
      {"id", omlox_uuid("trackable", tag)}, {"type", "omlox"}, {"name", tag}, {"location_providers", {tag}}};
}

json omlox_fence(const OmloxContext& ctx, const Zone& zone, double exit_tolerance, OmloxCrs crs) {
  const double bottom = std::isfinite(zone.bottom()) ? zone.bottom() : 0.0;
  json ring = json::array();
  const auto vertex = [&](const Vec2& v) {
    if (crs == OmloxCrs::kWgs84) {
      if (ctx.georeference == nullptr) throw std::invalid_argument("no georeference configured");
      const Geodetic g = ctx.georeference->to_wgs84({v.x(), v.y(), bottom});
      return json::array({g.lon, g.lat});
    }
    return json::array({v.x(), v.y()});
  };
  for (const Vec2& v : zone.polygon) ring.push_back(vertex(v));
  if (!zone.polygon.empty()) ring.push_back(vertex(zone.polygon.front()));  // GeoJSON rings are closed
  json j = {{"id", omlox_uuid("fence", zone.name)},
            {"name", zone.name},
            {"region", {{"type", "Polygon"}, {"coordinates", {ring}}}},
            {"crs", crs_name(crs)},
            {"exit_tolerance", exit_tolerance}};
  if (crs == OmloxCrs::kLocal) j["zone_id"] = ctx.site.name;
  if (zone.floor >= 0) j["floor"] = zone.floor;
  if (std::isfinite(zone.bottom()) && std::isfinite(zone.top())) j["extrusion"] = zone.top() - zone.bottom();
  j["properties"] = {{"z_min", std::isfinite(zone.bottom()) ? json(zone.bottom()) : json(nullptr)},
                     {"z_max", std::isfinite(zone.top()) ? json(zone.top()) : json(nullptr)},
                     {"dwell", zone.dwell}};
  return j;
}

std::optional<json> omlox_fence_event(const OmloxContext& ctx, const ZoneEvent& e, double wall,
                                      OmloxCrs crs) {
  if (e.kind == ZoneEventKind::kDwell) return std::nullopt;
  Fix at;
  at.tag = e.tag;
  at.t = e.t;
  at.p = e.p;
  json j = {{"id", omlox_uuid("fence_event",
                              fmt::format("{}/{}/{}/{}", e.tag, e.zone, e.t, zone_event_name(e.kind)))},
            {"fence_id", omlox_uuid("fence", e.zone)},
            {"provider_id", e.tag},
            {"trackables", {omlox_uuid("trackable", e.tag)}},
            {"location", omlox_location(ctx, at, e.floor, wall, crs)},
            {"event_type", e.kind == ZoneEventKind::kEnter ? "region_entry" : "region_exit"},
            {"object_type", "provider"},
            {"entry_time", format_utc(timestamp_of(e.since, wall))}};
  if (e.kind == ZoneEventKind::kExit) {
    j["exit_time"] = format_utc(timestamp_of(e.t, wall));
    j["properties"] = {{"reason", e.reason}, {"zone", e.zone}};
  } else {
    j["properties"] = {{"zone", e.zone}};
  }
  return j;
}

std::string omlox_error(int status, std::string_view message) {
  const char* type = status == 400   ? "bad_request"
                     : status == 401 ? "unauthorized"
                     : status == 403 ? "forbidden"
                     : status == 404 ? "not_found"
                                     : "error";
  return json{{"type", type}, {"code", status}, {"message", message}}.dump();
}

}  // namespace rtls::serve
