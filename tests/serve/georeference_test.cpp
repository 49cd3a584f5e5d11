// The site frame on the Earth: exact cases against the ellipsoid's own formulas (meridian and
// prime-vertical radii), the bearing of the x axis, a UTM zone's central meridian, round trips, and
// the configuration's errors.
#include "rtls/serve/georeference.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "rtls/serve/config.hpp"

namespace rtls::serve {
namespace {

constexpr double kA = 6378137.0;            // WGS84 semi-major axis, m
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
constexpr double kDeg = M_PI / 180.0;

// Metres per degree of latitude and of longitude at latitude phi (radians) and ellipsoidal height h:
// the meridian radius M and the prime-vertical radius N, each grown by h (at 110 m that is 1.7e-5
// of the step, which the test resolves).
double meridian_m_per_deg(double phi, double h = 110.0) {
  const double w = 1.0 - kE2 * std::sin(phi) * std::sin(phi);
  return (kA * (1.0 - kE2) / std::pow(w, 1.5) + h) * kDeg;
}
double parallel_m_per_deg(double phi, double h = 110.0) {
  return (kA / std::sqrt(1.0 - kE2 * std::sin(phi) * std::sin(phi)) + h) * std::cos(phi) * kDeg;
}

GeoreferenceSpec bielefeld(double bearing) {
  GeoreferenceSpec s;
  s.kind = GeoreferenceSpec::Kind::kTopocentric;
  s.lat = 52.0379;
  s.lon = 8.4933;
  s.height = 110.0;
  s.x_bearing = bearing;
  return s;
}

TEST(Georeference, TopocentricOriginAndSmallStepsMatchTheEllipsoid) {
  const Georeference g(bielefeld(90.0));  // x east, y north
  const Geodetic o = g.to_wgs84({0, 0, 0});
  EXPECT_NEAR(o.lat, 52.0379, 1e-10);
  EXPECT_NEAR(o.lon, 8.4933, 1e-10);
  EXPECT_NEAR(o.height, 110.0, 1e-6);
  const double phi = 52.0379 * kDeg;
  // 10 m north and 10 m east: first-order steps; the curvature terms are below 1e-9 degree here.
  const Geodetic n = g.to_wgs84({0, 10, 0});
  EXPECT_NEAR((n.lat - o.lat) * meridian_m_per_deg(phi), 10.0, 1e-4);
  EXPECT_NEAR(n.lon, o.lon, 1e-10);
  const Geodetic e = g.to_wgs84({10, 0, 0});
  EXPECT_NEAR((e.lon - o.lon) * parallel_m_per_deg(phi), 10.0, 1e-4);
  EXPECT_NEAR(e.lat, o.lat, 1e-8);  // the tangent plane leaves the ellipsoid by ~8 µm: no lat change to 1e-8
  // Up is up: 3 m above the origin.
  EXPECT_NEAR(g.to_wgs84({0, 0, 3}).height, 113.0, 1e-6);
  // Over 100 m the tangent plane rises above the ellipsoid by d²/2R ≈ 0.8 mm.
  EXPECT_NEAR(g.to_wgs84({100, 0, 0}).height - 110.0, 100.0 * 100.0 / (2 * 6.38e6), 1e-4);
}

TEST(Georeference, TheBearingTurnsTheSiteFrame) {
  // x along north (bearing 0): +x goes north and +y west.
  const Georeference g(bielefeld(0.0));
  const Geodetic o = g.to_wgs84({0, 0, 0});
  const Geodetic x = g.to_wgs84({10, 0, 0});
  const Geodetic y = g.to_wgs84({0, 10, 0});
  const double phi = 52.0379 * kDeg;
  EXPECT_NEAR((x.lat - o.lat) * meridian_m_per_deg(phi), 10.0, 1e-4);
  EXPECT_NEAR((y.lon - o.lon) * parallel_m_per_deg(phi), -10.0, 1e-4);
  // Bearing 30°: +x has 5 m east and 8.660 m north in 10 m.
  const Georeference t(bielefeld(30.0));
  const Geodetic p = t.to_wgs84({10, 0, 0});
  EXPECT_NEAR((p.lon - o.lon) * parallel_m_per_deg(phi), 5.0, 1e-4);
  EXPECT_NEAR((p.lat - o.lat) * meridian_m_per_deg(phi), 10.0 * std::cos(30 * kDeg), 1e-4);
}

TEST(Georeference, RoundTripsAndNaN) {
  for (const double bearing : {90.0, 0.0, 213.5}) {
    const Georeference g(bielefeld(bearing));
    for (const Vec3& p : {Vec3(0, 0, 0), Vec3(12.5, -40.25, 3.1), Vec3(-250, 310, -2)}) {
      const Vec3 back = g.from_wgs84(g.to_wgs84(p));
      EXPECT_LT((back - p).norm(), 1e-6) << bearing << " " << p.transpose();
    }
  }
  const Georeference g(bielefeld(90));
  EXPECT_TRUE(std::isnan(g.to_wgs84({NAN, 0, 0}).lat));
  EXPECT_TRUE(std::isnan(g.from_wgs84({NAN, 52, 0}).x()));
}

TEST(Georeference, ProjectedCrsOnAUtmCentralMeridian) {
  // ETRS89 / UTM 32N: the central meridian is 9°E, where easting is 500 000 m.
  GeoreferenceSpec s;
  s.kind = GeoreferenceSpec::Kind::kProjected;
  s.crs = "EPSG:25832";
  s.origin = {500000.0, 5765000.0, 70.0};
  const Georeference g(s);
  const Geodetic o = g.to_wgs84({0, 0, 0});
  EXPECT_NEAR(o.lon, 9.0, 1e-9);
  EXPECT_NEAR(o.height, 70.0, 1e-9);  // heights pass through
  EXPECT_GT(o.lat, 52.0);
  EXPECT_LT(o.lat, 52.1);
  // On the central meridian, grid north is true north and the scale factor is k0 = 0.9996: 1000 m of
  // northing are 1000 / 0.9996 m on the ellipsoid.
  const Geodetic n = g.to_wgs84({0, 1000, 0});
  EXPECT_NEAR(n.lon, 9.0, 1e-9);
  const double phi = 0.5 * (o.lat + n.lat) * kDeg;
  EXPECT_NEAR((n.lat - o.lat) * meridian_m_per_deg(phi, 0.0), 1000.0 / 0.9996, 0.01);
  const Vec3 p(123.0, -45.0, 2.0);
  EXPECT_LT((g.from_wgs84(g.to_wgs84(p)) - p).norm(), 1e-6);
}

TEST(Georeference, BadSpecsAreRefusedByName) {
  GeoreferenceSpec s;
  s.kind = GeoreferenceSpec::Kind::kProjected;
  s.crs = "EPSG:999999";
  try {
    Georeference g(s);
    ADD_FAILURE() << "an unknown CRS was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("EPSG:999999"), std::string::npos) << e.what();
  }
  GeoreferenceSpec t = bielefeld(90);
  t.lat = 91;
  EXPECT_THROW(Georeference{t}, std::invalid_argument);
  EXPECT_THROW(Georeference{GeoreferenceSpec{}}, std::invalid_argument);
}

TEST(Georeference, ConfigReadsBothFormsAndNamesErrors) {
  const std::string anchors = "anchors: [{id: A, position: [0, 0, 0]}]\n";
  ServerConfig c = parse_config(anchors + "georeference: {lat: 52.5, lon: 13.4, height: 34, x_bearing: 45}\n",
                                "site.yaml", ".");
  EXPECT_EQ(c.georeference.kind, GeoreferenceSpec::Kind::kTopocentric);
  EXPECT_DOUBLE_EQ(c.georeference.lat, 52.5);
  EXPECT_DOUBLE_EQ(c.georeference.lon, 13.4);
  EXPECT_DOUBLE_EQ(c.georeference.height, 34);
  EXPECT_DOUBLE_EQ(c.georeference.x_bearing, 45);
  c = parse_config(anchors + "georeference: {crs: 'EPSG:25833', origin: [391000, 5820000, 34]}\n",
                   "site.yaml", ".");
  EXPECT_EQ(c.georeference.kind, GeoreferenceSpec::Kind::kProjected);
  EXPECT_EQ(c.georeference.crs, "EPSG:25833");
  EXPECT_DOUBLE_EQ(c.georeference.origin.x(), 391000);
  EXPECT_DOUBLE_EQ(c.georeference.x_bearing, 90);
  const auto error_of = [&](const std::string& g) {
    try {
      parse_config(anchors + g, "site.yaml", ".");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("georeference: {lat: 95, lon: 0}\n").find("georeference.lat"), std::string::npos);
  EXPECT_NE(error_of("georeference: {lat: 5}\n").find("georeference.lon"), std::string::npos);
  EXPECT_NE(error_of("georeference: {lat: 5, lon: 5, crs: 'EPSG:4326'}\n").find("not both"),
            std::string::npos);
  EXPECT_NE(error_of("georeference: {lat: 5, lon: 5, origin: [0, 0, 0]}\n").find("georeference.origin"),
            std::string::npos);
  EXPECT_NE(error_of("georeference: {crs: 'EPSG:25832'}\n").find("georeference.origin"), std::string::npos);
  EXPECT_NE(error_of("georeference: {lat: 5, lon: 5, bearing: 3}\n").find("georeference.bearing"),
            std::string::npos);
}

}  // namespace
}  // namespace rtls::serve
