// The omlox™ hub v2 REST subset (docs/server.md §omlox), read-only: providers, trackables, their
// locations and the fences, in crs local or (with a georeference) EPSG:4326; and the publication of
// fixes and zone events to /v2/ws/socket subscribers.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "omlox.hpp"
#include "omlox_ws.hpp"
#include "rtls/serve/server.hpp"
#include "rtls/serve/text.hpp"
#include "rtls/serve/url.hpp"
#include "server_inputs.hpp"

namespace rtls::serve {

using nlohmann::json;

namespace {

HttpResponse ok(const json& j) { return {200, "application/json", j.dump()}; }
HttpResponse fail(int status, std::string_view message) {
  return {status, "application/json", omlox_error(status, message)};
}

// "/v2/providers/FF1/location" → {"providers", "FF1", "location"}
std::vector<std::string> segments(std::string_view path) {
  std::vector<std::string> out;
  path.remove_prefix(4);  // "/v2/"
  while (!path.empty()) {
    const size_t slash = path.find('/');
    out.push_back(percent_decode(path.substr(0, slash), false));
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash + 1);
  }
  return out;
}

}  // namespace

HttpResponse Server::api_omlox(const HttpRequest& r) {
  if (r.method != "GET" && r.method != "HEAD")
    return fail(405, "this omlox hub subset is read-only: change zones with /api/zones (docs/server.md)");
  const std::optional<OmloxCrs> crs = omlox_crs(query_param(r.query, "crs"));
  if (!crs) return fail(400, "crs: served are \"local\" and \"EPSG:4326\"");
  if (*crs == OmloxCrs::kWgs84 && !in_->georeference)
    return fail(400, "crs EPSG:4326: the site has no georeference (configure georeference:, docs/server.md)");
  const OmloxContext ctx{config_.site, in_->georeference.get(), config_.instance};
  const std::vector<std::string> s = segments(r.path);
  if (s.empty()) return fail(404, "no such omlox resource");
  const auto location_of = [&](const std::string& tag) -> HttpResponse {
    const auto t = state_.tag(tag);
    if (!t) return fail(404, fmt::format("no location of provider '{}'", printable(tag)));
    return ok(omlox_location(ctx, t->fix, t->floor, t->last_seen, *crs));
  };
  const auto tag_of_trackable = [&](const std::string& id) -> std::optional<std::string> {
    for (const TagSnapshot& t : state_.tags())
      if (omlox_uuid("trackable", t.fix.tag) == id) return t.fix.tag;
    return std::nullopt;
  };
  if (s[0] == "providers") {
    if (s.size() == 1) {
      json out = json::array();
      for (const TagSnapshot& t : state_.tags()) out.push_back(omlox_provider(t.fix.tag));
      return ok(out);
    }
    if (s.size() == 2 && s[1] == "locations") {
      json out = json::array();
      for (const TagSnapshot& t : state_.tags())
        out.push_back(omlox_location(ctx, t.fix, t.floor, t.last_seen, *crs));
      return ok(out);
    }
    if (s.size() == 2 || (s.size() == 3 && s[2] == "location")) {
      if (!state_.tag(s[1])) return fail(404, fmt::format("no provider '{}'", printable(s[1])));
      return s.size() == 2 ? ok(omlox_provider(s[1])) : location_of(s[1]);
    }
  } else if (s[0] == "trackables") {
    if (s.size() == 1) {
      json out = json::array();
      for (const TagSnapshot& t : state_.tags()) out.push_back(omlox_trackable(t.fix.tag));
      return ok(out);
    }
    if (s.size() == 2 || (s.size() == 3 && s[2] == "location")) {
      const auto tag = tag_of_trackable(s[1]);
      if (!tag) return fail(404, fmt::format("no trackable '{}'", printable(s[1])));
      return s.size() == 2 ? ok(omlox_trackable(*tag)) : location_of(*tag);
    }
  } else if (s[0] == "fences") {
    const auto set = zones_.zones();
    const double tolerance = zones_.hysteresis().exit_margin;
    if (s.size() == 1) {
      json out = json::array();
      for (const Zone& z : set->zones) out.push_back(omlox_fence(ctx, z, tolerance, *crs));
      return ok(out);
    }
    if (s.size() == 2) {
      for (const Zone& z : set->zones)
        if (omlox_uuid("fence", z.name) == s[1]) return ok(omlox_fence(ctx, z, tolerance, *crs));
      return fail(404, fmt::format("no fence '{}'", printable(s[1])));
    }
  }
  return fail(404,
              fmt::format("no omlox resource {} (served: providers, trackables, fences, their locations)",
                          printable(r.path)));
}

void Server::publish_omlox_location(const Fix& fix, int floor) {
  const OmloxContext ctx{config_.site, in_->georeference.get(), config_.instance};
  const double wall = unix_now();
  for (const OmloxCrs crs : {OmloxCrs::kLocal, OmloxCrs::kWgs84}) {
    if (crs == OmloxCrs::kWgs84 && !in_->georeference) continue;
    const std::string& stream = omlox_stream(OmloxTopic::kLocationUpdates, crs);
    if (!omlox_hub_.wanted(stream)) continue;
    omlox_hub_.publish(stream,
                       std::make_shared<const std::string>(omlox_ws_message(
                           OmloxTopic::kLocationUpdates, crs, omlox_location(ctx, fix, floor, wall, crs))));
  }
}

void Server::publish_omlox_fence_event(const ZoneEvent& event) {
  const OmloxContext ctx{config_.site, in_->georeference.get(), config_.instance};
  const double wall = unix_now();
  for (const OmloxCrs crs : {OmloxCrs::kLocal, OmloxCrs::kWgs84}) {
    if (crs == OmloxCrs::kWgs84 && !in_->georeference) continue;
    const std::string& stream = omlox_stream(OmloxTopic::kFenceEvents, crs);
    if (!omlox_hub_.wanted(stream)) continue;
    const auto item = omlox_fence_event(ctx, event, wall, crs);
    if (!item) return;  // a dwell: no omlox counterpart
    omlox_hub_.publish(
        stream, std::make_shared<const std::string>(omlox_ws_message(OmloxTopic::kFenceEvents, crs, *item)));
  }
}

}  // namespace rtls::serve
