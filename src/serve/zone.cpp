#include "rtls/serve/zone.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "rtls/serve/site.hpp"
#include "rtls/serve/text.hpp"

namespace rtls::serve {
namespace {

// Twice the signed area of (a, b, p): > 0 when p is left of a→b. Its sign is the only rounding that
// decides containment, hence the exactness note in zone.hpp.
double cross(const Vec2& a, const Vec2& b, const Vec2& p) {
  return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

int sign(double v) { return (v > 0) - (v < 0); }

// p on the closed segment a–b, given that it is on the line through them.
bool within_box(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  return cross(a, b, p) == 0.0 && within_box(a, b, p);
}

bool segments_touch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = sign(cross(a, b, c)), o2 = sign(cross(a, b, d));
  const int o3 = sign(cross(c, d, a)), o4 = sign(cross(c, d, b));
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && within_box(a, b, c)) || (o2 == 0 && within_box(a, b, d)) ||
         (o3 == 0 && within_box(c, d, a)) || (o4 == 0 && within_box(c, d, b));
}

double segment_distance(const Vec2& a, const Vec2& b, const Vec2& p) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + u * ab - p).norm();
}

std::string floor_names(std::span<const Floor> floors) {
  std::string out;
  for (size_t i = 0; i < floors.size() && i < 20; ++i) out += (i ? ", " : "") + floors[i].name;
  if (floors.size() > 20) out += ", …";
  return out;
}

}  // namespace

bool polygon_contains(std::span<const Vec2> poly, const Vec2& p) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2& a = poly[j];
    const Vec2& b = poly[i];
    if (on_segment(a, b, p)) return true;
    // Crossing number with the half-open rule on y (a vertex on the ray counts for one of its two
    // edges only); the side of the crossing is the sign of the cross product, so no division rounds.
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double c = cross(a, b, p);
      if (b.y() > a.y() ? c > 0 : c < 0) inside = !inside;
    }
  }
  return inside;
}

double polygon_area2(std::span<const Vec2> poly) {
  double s = 0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    s += (poly[j].x() - poly[0].x()) * (poly[i].y() - poly[0].y()) -
         (poly[i].x() - poly[0].x()) * (poly[j].y() - poly[0].y());
  return s;
}

bool polygon_self_intersects(std::span<const Vec2> poly) {
  const size_t n = poly.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = poly[i];
    const Vec2& b = poly[(i + 1) % n];
    const Vec2& c = poly[(i + 2) % n];
    // Neighbours share b: they overlap only when c lies back along a→b.
    if (cross(a, b, c) == 0.0 && (b - a).dot(c - b) < 0) return true;
    for (size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // the closing edge is the first one's neighbour
      if (segments_touch(a, b, poly[j], poly[(j + 1) % n])) return true;
    }
  }
  return false;
}

Zone Zone::box(std::string name, const Vec3& min, const Vec3& max) {
  Zone z;
  z.name = std::move(name);
  z.polygon = {{min.x(), min.y()}, {max.x(), min.y()}, {max.x(), max.y()}, {min.x(), max.y()}};
  z.z_min = min.z();
  z.z_max = max.z();
  return z;
}

bool Zone::contains(const Vec3& p) const {
  if (floor >= 0) {
    // Exactly Site::floor_of's comparisons (slab ≤ z + tolerance), so a floor zone and the fix's
    // floor never disagree.
    const double z = p.z() + floor_tolerance;
    if (!(z_min <= z && z < z_max)) return false;
  } else if (!(z_min <= p.z() && p.z() <= z_max)) {
    return false;
  }
  return polygon_contains(polygon, p.head<2>());
}

double Zone::distance(const Vec3& p) const {
  if (!p.allFinite()) return std::numeric_limits<double>::infinity();
  double dxy = 0;
  if (!polygon_contains(polygon, p.head<2>())) {
    dxy = std::numeric_limits<double>::infinity();
    for (size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++)
      dxy = std::min(dxy, segment_distance(polygon[j], polygon[i], p.head<2>()));
  }
  const double dz = p.z() < bottom() ? bottom() - p.z() : (p.z() > top() ? p.z() - top() : 0.0);
  return std::hypot(dxy, dz);
}

Zone build_zone(const ZoneSpec& s, std::span<const Floor> floors, double floor_tolerance) {
  Zone z;
  if (s.name.empty() || s.name.size() > 255) throw ZoneError("name", "must have 1 to 255 bytes");
  if (!valid_utf8(s.name) ||
      std::any_of(s.name.begin(), s.name.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
    throw ZoneError("name", "must be UTF-8 text without control characters");
  z.name = s.name;
  if (s.polygon.size() < 3) throw ZoneError("polygon", "needs at least 3 vertices [[x, y], ...]");
  if (s.polygon.size() > kMaxZoneVertices)
    throw ZoneError("polygon", fmt::format("at most {} vertices", kMaxZoneVertices));
  for (size_t i = 0; i < s.polygon.size(); ++i)
    if (!(std::abs(s.polygon[i].x()) <= 1e7 && std::abs(s.polygon[i].y()) <= 1e7))
      throw ZoneError(fmt::format("polygon[{}]", i), "coordinates must be finite, within 10 000 km");
  for (size_t i = 0; i < s.polygon.size(); ++i)
    if (s.polygon[i] == s.polygon[(i + 1) % s.polygon.size()])
      throw ZoneError(fmt::format("polygon[{}]", (i + 1) % s.polygon.size()), "repeats the vertex before it");
  if (polygon_area2(s.polygon) == 0.0) throw ZoneError("polygon", "has zero area");
  if (polygon_self_intersects(s.polygon))
    throw ZoneError("polygon", "edges cross or touch (the outline must be a simple polygon)");
  z.polygon = s.polygon;
  if (s.has_floor && s.has_z) throw ZoneError("floor", "give floor or z, not both");
  if (s.has_z) {
    if (!(std::isfinite(s.z_min) && std::isfinite(s.z_max) && s.z_min < s.z_max))
      throw ZoneError("z", "expected [zmin, zmax], finite, with zmin < zmax");
    z.z_min = s.z_min;
    z.z_max = s.z_max;
  }
  if (s.has_floor) {
    if (floors.empty()) throw ZoneError("floor", "the site has no floors (site.floors)");
    int i = s.floor_index;
    if (i < 0) {
      const auto it =
          std::find_if(floors.begin(), floors.end(), [&](const Floor& f) { return f.name == s.floor_name; });
      if (it == floors.end())
        throw ZoneError("floor", fmt::format("unknown floor '{}' (floors: {})", printable(s.floor_name),
                                             floor_names(floors)));
      i = static_cast<int>(it - floors.begin());
    } else if (i >= static_cast<int>(floors.size())) {
      throw ZoneError(
          "floor", fmt::format("no floor {} (the site has {}: 0 … {})", i, floors.size(), floors.size() - 1));
    }
    const auto k = static_cast<size_t>(i);
    z.floor = i;
    z.floor_tolerance = floor_tolerance;
    z.z_min = k == 0 ? -std::numeric_limits<double>::infinity() : floors[k].z;
    z.z_max = k + 1 < floors.size() ? floors[k + 1].z : std::numeric_limits<double>::infinity();
  }
  if (!(std::isfinite(s.dwell) && s.dwell >= 0 && s.dwell <= 1e9))
    throw ZoneError("dwell", "must be 0 … 1e9 s");
  z.dwell = s.dwell;
  return z;
}

}  // namespace rtls::serve
