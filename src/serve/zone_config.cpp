#include "zone_config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

namespace rtls::serve {
namespace {

using Field = sim::YamlField<ConfigError>;

// A ZoneError names a field ("polygon[2]", "floor"): the key path below the zone's entry.
[[noreturn]] void fail_at(const Field& zone, const ZoneError& e) {
  const std::string& f = e.field();
  const size_t bracket = f.find('[');
  if (bracket == std::string::npos) zone[f.c_str()].fail(e.what());
  const std::string key = f.substr(0, bracket);
  zone[key.c_str()].at(std::stoul(f.substr(bracket + 1))).fail(e.what());
}

ZoneSpec read_spec(const Field& z) {
  z.allow({"name", "polygon", "floor", "z", "dwell", "min", "max"});
  ZoneSpec s;
  s.name = z.required_text("name");
  if (z.has("min") || z.has("max")) {
    // The first form of zones: a box {min: [x, y, z], max: [x, y, z]}.
    if (z.has("polygon") || z.has("floor") || z.has("z")) z["min"].fail("give min/max or polygon, not both");
    const Vec3 lo = z.vec3("min"), hi = z.vec3("max");
    if (!(hi.array() > lo.array()).all()) z["max"].fail("max must exceed min on every axis");
    s.polygon = {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
    s.has_z = true;
    s.z_min = lo.z();
    s.z_max = hi.z();
  } else {
    const Field p = z.sequence("polygon");
    for (size_t i = 0; i < p.size(); ++i) {
      const Field v = p.at(i);
      if (!v.node().IsSequence() || v.size() != 2) v.fail("expected a vertex [x, y]");
      s.polygon.push_back({v.at(0).number(), v.at(1).number()});
    }
  }
  if (z.has("floor")) {
    const Field f = z["floor"];
    s.has_floor = true;
    int index = -1;
    // A number is the floor's index, anything else its name (floors without a name are named by index).
    if (f.node().IsScalar() && YAML::convert<int>::decode(f.node(), index) && index >= 0) {
      s.floor_index = index;
    } else {
      s.floor_name = f.text();
    }
  }
  if (z.has("z")) {
    const Field r = z["z"];
    if (!r.node().IsSequence() || r.size() != 2) r.fail("expected [zmin, zmax]");
    s.has_z = true;
    s.z_min = r.at(0).number();
    s.z_max = r.at(1).number();
  }
  s.dwell = z.non_negative("dwell", 0.0);
  return s;
}

}  // namespace

void read_zones(const Field& zs, Site& site) {
  std::set<std::string> names;
  if (zs.size() > kMaxZones) zs.fail(fmt::format("at most {} zones", kMaxZones));
  for (size_t i = 0; i < zs.size(); ++i) {
    const Field z = zs.at(i);
    const ZoneSpec spec = read_spec(z);
    try {
      site.zones.push_back(build_zone(spec, site.floors, site.floor_tolerance));
    } catch (const ZoneError& e) {
      fail_at(z, e);
    }
    if (!names.insert(spec.name).second) z["name"].fail(fmt::format("duplicate zone name '{}'", spec.name));
  }
}

void read_zone_exit(const Field& f, ZoneHysteresis& h) {
  f.allow({"margin", "fixes"});
  h.exit_margin = f.non_negative("margin", h.exit_margin);
  if (h.exit_margin > 1000) f["margin"].fail("must be at most 1000 m");
  const double n = f.number("fixes", h.exit_fixes);
  if (!(n >= 1 && n <= 1000) || n != std::floor(n)) f["fixes"].fail("must be a whole number in [1, 1000]");
  h.exit_fixes = static_cast<int>(n);
}

}  // namespace rtls::serve
