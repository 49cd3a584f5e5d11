// A zone of the site: a polygon in plan (x–y) over a height range, either given in metres or as one
// floor of the site. Zones are what integrators ask "is the forklift in the dock?" of, so every fix
// carries the zones it is in and tags raise enter / exit / dwell events (zone_events.hpp).
//
// Containment rule (exact, documented in docs/server.md §Zones): the polygon is closed — a point on an
// edge or a vertex is inside — and so is a height range [z_min, z_max]. A floor zone holds exactly the
// points whose Site::floor_of is that floor, so two stacked floor zones never share a point. The
// orientation tests are signs of double-precision cross products: without rounding (so exactly) when
// the coordinates are integers or binary fractions (0.5, 0.25, …) below 2^20 m; otherwise a point
// within about 1e-12 m of an edge may fall to either side.
#pragma once

#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtls/core/types.hpp"

namespace rtls::serve {

struct Floor;

struct Zone {
  std::string name;
  std::vector<Vec2> polygon;  ///< x–y outline, either orientation, implicitly closed, ≥ 3 vertices
  /// Height range, m. For a floor zone the slab heights: floors[i].z (−∞ for the lowest floor) and
  /// floors[i + 1].z (+∞ for the highest), compared as Site::floor_of does.
  double z_min = -std::numeric_limits<double>::infinity();
  double z_max = std::numeric_limits<double>::infinity();
  int floor = -1;                ///< ≥ 0: the zone is this floor of the site
  double floor_tolerance = 0.0;  ///< a floor zone's Site::floor_tolerance, m
  double dwell = 0.0;            ///< s inside before the one dwell event; 0 = no dwell event

  /// The old configuration form {name, min, max}: a rectangle over [min.z, max.z].
  static Zone box(std::string name, const Vec3& min, const Vec3& max);

  bool contains(const Vec3& p) const;
  /// 0 inside, else the distance from p to the zone (the prism of the polygon over the height range), m.
  double distance(const Vec3& p) const;
  /// The height range in metres: for a floor zone [floors[i].z − tolerance, floors[i + 1].z − tolerance).
  double bottom() const { return floor >= 0 ? z_min - floor_tolerance : z_min; }
  double top() const { return floor >= 0 ? z_max - floor_tolerance : z_max; }
};

/// When a tag counts as having left a zone (zone_events.hpp): `exit_fixes` consecutive fixes, each
/// more than `exit_margin` m from the zone. YAML site.zone_exit: {margin, fixes}.
struct ZoneHysteresis {
  double exit_margin = 0.5;  ///< m
  int exit_fixes = 3;
};

/// A zone as written in YAML or a REST body, before the floor is looked up and the shape checked.
struct ZoneSpec {
  std::string name;
  std::vector<Vec2> polygon;
  bool has_floor = false;
  int floor_index = -1;    ///< the floor as a number
  std::string floor_name;  ///< or by name (floor_index < 0)
  bool has_z = false;
  double z_min = 0.0, z_max = 0.0;
  double dwell = 0.0;
};

/// What is wrong with a zone, naming the field (`polygon`, `floor`, `z`, ...) it comes from.
class ZoneError : public std::invalid_argument {
 public:
  ZoneError(std::string field, const std::string& problem)
      : std::invalid_argument(problem), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Most zones a server holds (configured plus added over REST): every fix is tested against each.
inline constexpr size_t kMaxZones = 256;
/// Most vertices of one zone (the self-intersection check is quadratic, and REST bodies are untrusted).
inline constexpr size_t kMaxZoneVertices = 1000;

/// Checks the spec and resolves its floor; ZoneError naming the field. A polygon must have 3 …
/// kMaxZoneVertices finite vertices within 10 000 km, a non-zero area and no crossing or touching
/// edges; a name 1 … 255 bytes of valid UTF-8; a floor must exist; z needs z_min < z_max; dwell ≥ 0.
Zone build_zone(const ZoneSpec& spec, std::span<const Floor> floors, double floor_tolerance);

/// Closed point-in-polygon: true on an edge or vertex.
bool polygon_contains(std::span<const Vec2> polygon, const Vec2& p);
/// Twice the signed area (positive counter-clockwise).
double polygon_area2(std::span<const Vec2> polygon);
/// Whether two edges that are not neighbours touch or cross, or two neighbours fold back on each other.
bool polygon_self_intersects(std::span<const Vec2> polygon);

}  // namespace rtls::serve
