// omlox™ hub v2 objects made from what the server holds (docs/server.md §omlox): each tag is a UWB
// location provider and one trackable, each zone a fence, each fix a Location, each zone enter or
// exit a fence event. Positions are given in the site frame (crs "local", z above the tag's floor
// slab, as omlox's default elevation_ref "floor" means) or, with a georeference, in WGS84
// (crs "EPSG:4326": longitude, latitude, ellipsoidal height). Internal: rest and WebSocket code.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "rtls/core/fix.hpp"
#include "rtls/serve/georeference.hpp"
#include "rtls/serve/site.hpp"
#include "rtls/serve/zone_events.hpp"

namespace rtls::serve {

enum class OmloxCrs { kLocal, kWgs84 };

/// "local" or "EPSG:4326" (also "wgs84"); nullopt for anything else (defined in omlox_ws.cpp).
std::optional<OmloxCrs> omlox_crs(std::string_view text);

struct OmloxContext {
  const Site& site;
  const Georeference* georeference = nullptr;  ///< null: only crs local can be served
  std::string_view instance;
};

/// A name-based UUID (RFC 4122 version 5, SHA-1) in the uwb-rtls namespace: the same tag or zone
/// name always gives the same trackable or fence id, across restarts and instances.
std::string omlox_uuid(std::string_view kind, std::string_view name);

/// A Location; crs kWgs84 needs a georeference (std::invalid_argument otherwise). `wall` is the
/// publication time (timestamp_sent). The fix time is timestamp_generated when it is a Unix time
/// (after 2001); a simulation's or replay's own clock is not, and then the publication time stands in.
nlohmann::json omlox_location(const OmloxContext& ctx, const Fix& fix, int floor, double wall, OmloxCrs crs);
nlohmann::json omlox_provider(std::string_view tag);
nlohmann::json omlox_trackable(std::string_view tag);
nlohmann::json omlox_fence(const OmloxContext& ctx, const Zone& zone, double exit_tolerance, OmloxCrs crs);
/// enter → region_entry, exit → region_exit; a dwell has no omlox counterpart (nullopt).
std::optional<nlohmann::json> omlox_fence_event(const OmloxContext& ctx, const ZoneEvent& event, double wall,
                                                OmloxCrs crs);
/// The omlox error object of the REST API: {"type", "code", "message"}.
std::string omlox_error(int status, std::string_view message);

}  // namespace rtls::serve
