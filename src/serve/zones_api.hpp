// The zone JSON of /api/zones and /api/site (zones_api.cpp).
#pragma once

#include <nlohmann/json.hpp>
#include <span>

#include "rtls/serve/site.hpp"

namespace rtls::serve {

/// {"name", "polygon": [[x, y], ...], "floor": index or null, "z": [bottom, top], "dwell",
///  "min": [x, y, bottom], "max": [x, y, top]}: min/max are the zone's bounding box (older clients
/// draw it); heights that are unbounded are null.
nlohmann::json zone_json(const Zone& zone, std::span<const Floor> floors);
nlohmann::json zones_json(std::span<const Zone> zones, std::span<const Floor> floors);

struct HttpRequest;
/// The query parameter `key` as a finite number (rest_api.cpp); `fallback` when absent, and
/// ok = false when present but not a number.
double number_param(const HttpRequest& r, const char* key, double fallback, bool& ok);

}  // namespace rtls::serve
