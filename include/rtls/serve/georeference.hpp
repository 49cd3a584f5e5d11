// Where the site frame lies on the Earth, so that positions can be served as WGS84 longitude and
// latitude (omlox™ Location objects, GeoJSON). Two ways to say it:
//  - topocentric: the WGS84 point under the site origin (lat, lon, ellipsoidal height) and the
//    bearing of the site's +x axis; the site frame is then the local east-north-up plane there,
//    turned by that bearing (exact on the ellipsoid, no flat-Earth approximation);
//  - projected: a PROJ CRS such as EPSG:25832 (ETRS89 / UTM 32N), the site origin's easting,
//    northing and height in it, and the +x axis's bearing from grid north (what a surveyor's plan
//    gives). Heights pass through: no geoid model is applied.
// Transforms run on PROJ (Debian libproj-dev); one PROJ object is shared under a mutex, since a PJ
// must not be used by two threads at once.
#pragma once

#include <memory>
#include <string>

#include "rtls/core/types.hpp"

namespace rtls::serve {

struct GeoreferenceSpec {
  enum class Kind { kNone, kTopocentric, kProjected };
  Kind kind = Kind::kNone;
  double lat = 0.0, lon = 0.0, height = 0.0;  ///< topocentric: the site origin, deg, deg, m
  std::string crs;                            ///< projected: "EPSG:25832", any PROJ CRS string
  Vec3 origin = Vec3::Zero();                 ///< projected: the site origin in that CRS
  double x_bearing = 90.0;  ///< deg clockwise from (grid) north to the site's +x axis; 90 = east
  bool enabled() const { return kind != Kind::kNone; }
};

struct Geodetic {
  double lon = 0.0, lat = 0.0, height = 0.0;  ///< WGS84 degrees, metres
};

class Georeference {
 public:
  /// std::invalid_argument naming the problem (latitude out of range, unknown CRS, ...).
  explicit Georeference(const GeoreferenceSpec& spec);
  ~Georeference();
  Georeference(const Georeference&) = delete;
  Georeference& operator=(const Georeference&) = delete;

  const GeoreferenceSpec& spec() const { return spec_; }
  /// Site metres to WGS84; NaN coordinates in give NaN out.
  Geodetic to_wgs84(const Vec3& site) const;
  /// WGS84 to site metres (the inverse; omlox location updates come in as WGS84).
  Vec3 from_wgs84(const Geodetic& g) const;
  /// The EPSG code of the output CRS as omlox names it: "EPSG:4326".
  static const char* wgs84_crs() { return "EPSG:4326"; }

 private:
  struct Impl;
  GeoreferenceSpec spec_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rtls::serve
