// site.zones and site.zone_exit of the YAML configuration (docs/server.md §Zones). Apart from
// config.cpp so that the zone keys live with the zones.
#pragma once

#include "rtls/serve/config.hpp"
#include "rtls/sim/yaml_field.hpp"

namespace rtls::serve {

/// Reads the list into site.zones (after site.floors and floor_tolerance): ConfigError naming the key
/// path (site.zones[2].floor: unknown floor 'roof' (floors: ground, first)).
void read_zones(const sim::YamlField<ConfigError>& zones, Site& site);
/// site.zone_exit: {margin: 0.5, fixes: 3}.
void read_zone_exit(const sim::YamlField<ConfigError>& f, ZoneHysteresis& h);

}  // namespace rtls::serve
