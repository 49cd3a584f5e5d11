// Zone geometry (the closed point-in-polygon rule, heights, floors) and the site.zones configuration.
// Coordinates are integers and binary fractions, where the rule is exact (zone.hpp).
#include <gtest/gtest.h>

#include "rtls/serve/config.hpp"
#include "rtls/serve/site.hpp"
#include "rtls/serve/zone.hpp"

namespace rtls::serve {
namespace {

ZoneSpec spec_of(std::string name, std::vector<Vec2> polygon) {
  ZoneSpec s;
  s.name = std::move(name);
  s.polygon = std::move(polygon);
  return s;
}

std::vector<Vec2> square() { return {{0, 0}, {4, 0}, {4, 4}, {0, 4}}; }
// A "U" opening upwards: the notch x in (1, 3), y in (1, 4] is outside.
std::vector<Vec2> u_shape() { return {{0, 0}, {4, 0}, {4, 4}, {3, 4}, {3, 1}, {1, 1}, {1, 4}, {0, 4}}; }

TEST(ZoneGeometry, ConvexPolygonInteriorExteriorEdgesAndVerticesAreExact) {
  const auto sq = square();
  EXPECT_TRUE(polygon_contains(sq, {2, 2}));
  EXPECT_TRUE(polygon_contains(sq, {0.5, 3.75}));
  EXPECT_FALSE(polygon_contains(sq, {-0.5, 2}));
  EXPECT_FALSE(polygon_contains(sq, {4.5, 2}));
  EXPECT_FALSE(polygon_contains(sq, {2, 4.25}));
  // closed: every edge and vertex is inside
  for (const Vec2& p :
       {Vec2(0, 2), Vec2(4, 2), Vec2(2, 0), Vec2(2, 4), Vec2(0, 0), Vec2(4, 0), Vec2(4, 4), Vec2(0, 4)})
    EXPECT_TRUE(polygon_contains(sq, p)) << p.transpose();
  // just outside an edge by one binary step
  EXPECT_FALSE(polygon_contains(sq, {4 + 1.0 / 1024, 2}));
  EXPECT_FALSE(polygon_contains(sq, {2, -1.0 / 1024}));
  // a ray through a vertex counts one crossing, not two
  const std::vector<Vec2> diamond{{2, 0}, {4, 2}, {2, 4}, {0, 2}};
  EXPECT_TRUE(polygon_contains(diamond, {1, 2}));
  EXPECT_FALSE(polygon_contains(diamond, {-1, 2}));
  EXPECT_FALSE(polygon_contains(diamond, {-1, 0}));
  EXPECT_TRUE(polygon_contains(diamond, {3, 1}));  // on the edge (2,0)-(4,2)
  EXPECT_FALSE(polygon_contains(diamond, {3.5, 0.5}));
}

TEST(ZoneGeometry, ConcavePolygonKeepsItsNotchOutside) {
  const auto u = u_shape();
  EXPECT_TRUE(polygon_contains(u, {0.5, 3}));  // left arm
  EXPECT_TRUE(polygon_contains(u, {3.5, 3}));  // right arm
  EXPECT_TRUE(polygon_contains(u, {2, 0.5}));  // base
  EXPECT_FALSE(polygon_contains(u, {2, 2}));   // the notch
  EXPECT_FALSE(polygon_contains(u, {2, 4}));   // the notch's open top
  EXPECT_TRUE(polygon_contains(u, {2, 1}));    // the notch's bottom edge
  EXPECT_TRUE(polygon_contains(u, {1, 2.5}));  // its left edge
  EXPECT_TRUE(polygon_contains(u, {3, 1}));    // a reflex vertex
  // a horizontal ray from the notch passes both arms' vertical edges and the vertices at y = 4
  EXPECT_FALSE(polygon_contains(u, {2, 3.5}));
  EXPECT_FALSE(polygon_contains(u, {-1, 4}));
  EXPECT_FALSE(polygon_contains(u, {-1, 1}));
  // the same shape the other way round gives the same answers
  auto cw = u;
  std::reverse(cw.begin(), cw.end());
  for (const Vec2& p : {Vec2(0.5, 3), Vec2(2, 2), Vec2(2, 1), Vec2(3, 1), Vec2(2, 3.5), Vec2(2, 4)})
    EXPECT_EQ(polygon_contains(cw, p), polygon_contains(u, p)) << p.transpose();
}

TEST(ZoneGeometry, HeightRangeIsClosedAndFloorZonesFollowFloorOf) {
  ZoneSpec spec = spec_of("dock", square());
  spec.has_z = true;
  spec.z_min = 1.0;
  spec.z_max = 2.5;
  const Zone z = build_zone(spec, {}, 0.0);
  EXPECT_TRUE(z.contains({2, 2, 1.0}));
  EXPECT_TRUE(z.contains({2, 2, 2.5}));
  EXPECT_FALSE(z.contains({2, 2, 2.5 + 1.0 / 1024}));
  EXPECT_FALSE(z.contains({2, 2, 0.75}));
  EXPECT_FALSE(z.contains({2, 2, kNaN}));
  EXPECT_DOUBLE_EQ(z.distance({2, 2, 3.5}), 1.0);
  EXPECT_DOUBLE_EQ(z.distance({7, 8, 2}), 5.0);    // 3-4-5 from the corner (4, 4)
  EXPECT_DOUBLE_EQ(z.distance({7, 2, 6.5}), 5.0);  // 3 in x, 4 in z
  EXPECT_EQ(z.distance({2, 2, 2}), 0.0);

  Site site;
  site.floors = {{"ground", 0.0}, {"first", 3.0}, {"roof", 6.0}};
  site.floor_tolerance = 0.5;
  ZoneSpec first = spec_of("office", square());
  first.has_floor = true;
  first.floor_name = "first";
  const Zone f = build_zone(first, site.floors, site.floor_tolerance);
  EXPECT_EQ(f.floor, 1);
  EXPECT_DOUBLE_EQ(f.bottom(), 2.5);
  EXPECT_DOUBLE_EQ(f.top(), 5.5);
  for (double h = -1.0; h <= 8.0; h += 0.125)
    EXPECT_EQ(f.contains({1, 1, h}), site.floor_of(h) == 1) << "z = " << h;
  EXPECT_TRUE(f.contains({1, 1, 2.5}));   // the tolerance below the slab
  EXPECT_FALSE(f.contains({1, 1, 5.5}));  // there the roof begins
  ZoneSpec ground = spec_of("lobby", square());
  ground.has_floor = true;
  ground.floor_index = 0;
  const Zone g = build_zone(ground, site.floors, site.floor_tolerance);
  EXPECT_TRUE(g.contains({1, 1, -20}));  // below the lowest slab is its floor, as floor_of says
  EXPECT_FALSE(g.contains({1, 1, 2.5}));
}

TEST(ZoneGeometry, TheBoxFormIsARectangleOverItsHeights) {
  const Zone b = Zone::box("dock", {0, 0, 0}, {5, 20, 8});
  ASSERT_EQ(b.polygon.size(), 4u);
  EXPECT_TRUE(b.contains({5, 20, 8}));
  EXPECT_TRUE(b.contains({0, 0, 0}));
  EXPECT_FALSE(b.contains({5.5, 1, 1}));
  EXPECT_FALSE(b.contains({1, 1, 8.5}));
}

std::string zone_error(const ZoneSpec& spec, std::span<const Floor> floors = {}) {
  try {
    build_zone(spec, floors, 0.3);
  } catch (const ZoneError& e) {
    return e.field() + ": " + e.what();
  }
  return "";
}

TEST(ZoneGeometry, BadShapesAreRefusedNamingTheField) {
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {1, 0}})), "polygon: needs at least 3 vertices [[x, y], ...]");
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {1, 1}, {2, 2}})), "polygon: has zero area");
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {4, 4}, {4, 0}, {0, 2}})),
            "polygon: edges cross or touch (the outline must be a simple polygon)");  // a bow tie
  // a spike that folds back along its own edge
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {4, 0}, {4, 4}, {4, 2}, {0, 4}})).substr(0, 8), "polygon:");
  // two loops touching at one vertex
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {2, 2}, {4, 0}, {4, 4}, {2, 2}, {0, 4}})).substr(0, 8),
            "polygon:");
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {4, 0}, {4, 0}, {0, 4}})),
            "polygon[2]: repeats the vertex before it");
  EXPECT_EQ(zone_error(spec_of("a", {{0, 0}, {kNaN, 0}, {0, 4}})),
            "polygon[1]: coordinates must be finite, within 10 000 km");
  EXPECT_EQ(zone_error(spec_of("", square())), "name: must have 1 to 255 bytes");
  EXPECT_EQ(zone_error(spec_of("a\nb", square())), "name: must be UTF-8 text without control characters");
  ZoneSpec both = spec_of("a", square());
  both.has_floor = both.has_z = true;
  both.z_max = 1;
  EXPECT_EQ(zone_error(both), "floor: give floor or z, not both");
  ZoneSpec upside = spec_of("a", square());
  upside.has_z = true;
  upside.z_min = 2;
  upside.z_max = 1;
  EXPECT_EQ(zone_error(upside), "z: expected [zmin, zmax], finite, with zmin < zmax");
  ZoneSpec roof = spec_of("a", square());
  roof.has_floor = true;
  roof.floor_name = "roof";
  const std::vector<Floor> floors{{"ground", 0.0}, {"first", 3.0}};
  EXPECT_EQ(zone_error(roof, floors), "floor: unknown floor 'roof' (floors: ground, first)");
  EXPECT_EQ(zone_error(roof), "floor: the site has no floors (site.floors)");
  roof.floor_index = 2;
  EXPECT_EQ(zone_error(roof, floors), "floor: no floor 2 (the site has 2: 0 … 1)");
  ZoneSpec negative = spec_of("a", square());
  negative.dwell = -1;
  EXPECT_EQ(zone_error(negative), "dwell: must be 0 … 1e9 s");
}

const char* kAnchors = R"(
anchors:
  - {id: A1, position: [0, 0, 3]}
  - {id: A2, position: [40, 0, 3]}
  - {id: A3, position: [40, 20, 3]}
)";

std::string config_error(const std::string& site_yaml) {
  try {
    parse_config(site_yaml + kAnchors, "zones.yaml", "/tmp");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ZoneConfig, ReadsPolygonsFloorsHeightsDwellAndTheOldBoxes) {
  const ServerConfig c = parse_config(std::string(R"(
site:
  floors: [{name: ground, z: 0}, {name: mezzanine, z: 3.5}]
  zone_exit: {margin: 0.25, fixes: 2}
  zones:
    - {name: dock, min: [0, 0, 0], max: [5, 20, 8]}
    - {name: office, polygon: [[10, 0], [20, 0], [20, 10], [15, 15], [10, 10]], floor: mezzanine, dwell: 30}
    - {name: racks, polygon: [[30, 0], [40, 0], [40, 20]], z: [0, 2.5]}
    - {name: lobby, polygon: [[0, 0], [1, 0], [0, 1]], floor: 0}
)") + kAnchors,
                                      "zones.yaml", "/tmp");
  ASSERT_EQ(c.site.zones.size(), 4u);
  EXPECT_DOUBLE_EQ(c.site.zone_exit.exit_margin, 0.25);
  EXPECT_EQ(c.site.zone_exit.exit_fixes, 2);
  const Zone& office = c.site.zones[1];
  EXPECT_EQ(office.polygon.size(), 5u);
  EXPECT_EQ(office.floor, 1);
  EXPECT_DOUBLE_EQ(office.dwell, 30.0);
  EXPECT_TRUE(office.contains({15, 12, 4}));
  EXPECT_FALSE(office.contains({15, 12, 1}));  // ground floor
  EXPECT_FALSE(office.contains({19, 14, 4}));  // beyond the roof line (20, 10)-(15, 15)
  EXPECT_EQ(c.site.zones[2].z_max, 2.5);
  EXPECT_EQ(c.site.zones[3].floor, 0);
  EXPECT_EQ(c.site.zone_of({1, 1, 1}), "dock");
  EXPECT_EQ(c.site.zone_of({39, 10, 1}), "racks");
  EXPECT_EQ(c.site.zone_of({39, 10, 3}), "");
}

TEST(ZoneConfig, ErrorsNameTheKeyPath) {
  const std::string floors = "site:\n  floors: [{name: ground, z: 0}, {name: first, z: 3}]\n  zones:\n";
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]], floor: roof}\n"),
            "zones.yaml: site.zones[0].floor: unknown floor 'roof' (floors: ground, first)");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]], floor: 5}\n"),
            "zones.yaml: site.zones[0].floor: no floor 5 (the site has 2: 0 … 1)");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0]]}\n"),
            "zones.yaml: site.zones[0].polygon: needs at least 3 vertices [[x, y], ...]");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [4, 4], [4, 0], [0, 2]]}\n"),
            "zones.yaml: site.zones[0].polygon: edges cross or touch (the outline must be a simple polygon)");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [1, 0], [0, 1]]}\n"),
            "zones.yaml: site.zones[0].polygon[2]: repeats the vertex before it");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1], [0, 1]]}\n"),
            "zones.yaml: site.zones[0].polygon[1]: expected a vertex [x, y]");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]]}\n" +
                         "    - {name: a, polygon: [[5, 0], [6, 0], [5, 1]]}\n"),
            "zones.yaml: site.zones[1].name: duplicate zone name 'a'");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]], z: [3, 1]}\n"),
            "zones.yaml: site.zones[0].z: expected [zmin, zmax], finite, with zmin < zmax");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]], dwell: -5}\n"),
            "zones.yaml: site.zones[0].dwell: must be >= 0");
  EXPECT_EQ(config_error(floors + "    - {name: a, polygon: [[0, 0], [1, 0], [0, 1]], colour: red}\n"),
            "zones.yaml: site.zones[0].colour: unknown key (expected one of: name, polygon, floor, z, dwell, "
            "min, max)");
  EXPECT_EQ(config_error(floors + "    - {name: a, min: [0, 0, 0], max: [5, 0, 1]}\n"),
            "zones.yaml: site.zones[0].max: max must exceed min on every axis");
  EXPECT_EQ(config_error("site: {zone_exit: {fixes: 0}}\n"),
            "zones.yaml: site.zone_exit.fixes: must be a whole number in [1, 1000]");
}

}  // namespace
}  // namespace rtls::serve
