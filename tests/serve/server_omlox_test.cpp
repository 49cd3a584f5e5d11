// The omlox™ hub v2 subset against the real server, with a client written from the omlox data model:
// providers, trackables, fences and locations over REST in crs local and EPSG:4326, and the
// /v2/ws/socket protocol (subscribe → subscribed with an id → message objects with a payload), with
// location updates and fence events, and its error objects.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "rtls/serve/server.hpp"
#include "rtls/serve/wire.hpp"
#include "serve/lab_site.hpp"
#include "serve/omlox.hpp"
#include "support/http_test_client.hpp"
#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

constexpr double kLat = 52.0379, kLon = 8.4933, kHeight = 110.0;

ServerConfig omlox_config(bool georeferenced) {
  ServerConfig c = test::lab_config(1);
  c.site.zones = {Zone::box("dock", {6, 6, 0}, {9, 9, 3})};
  if (georeferenced) {
    c.georeference.kind = GeoreferenceSpec::Kind::kTopocentric;
    c.georeference.lat = kLat;
    c.georeference.lon = kLon;
    c.georeference.height = kHeight;
  }
  return c;
}

json get_json(unsigned short port, const std::string& target, int expect = 200) {
  const auto r = test::http_get(port, target);
  EXPECT_EQ(r.status, expect) << target << ": " << r.body;
  return json::parse(r.body, nullptr, false);
}

// Metres per degree of latitude / longitude on WGS84 at latitude phi (deg): the ellipsoid's radii.
double m_per_deg_lat(double phi) {
  const double e2 = 0.00669437999014, s = std::sin(phi * M_PI / 180);
  return 6378137.0 * (1 - e2) / std::pow(1 - e2 * s * s, 1.5) * M_PI / 180;
}
double m_per_deg_lon(double phi) {
  const double e2 = 0.00669437999014, s = std::sin(phi * M_PI / 180);
  return 6378137.0 / std::sqrt(1 - e2 * s * s) * std::cos(phi * M_PI / 180) * M_PI / 180;
}

const std::regex kIso(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d(\.\d+)?Z)");
const std::regex kUuid5(R"([0-9a-f]{8}-[0-9a-f]{4}-5[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12})");

TEST(Omlox, NameBasedIdsAreRfc4122Version5) {
  // The expected values come from Python's uuid.uuid5 with the same namespace and names.
  EXPECT_EQ(omlox_uuid("trackable", "T"), "9a87c12b-a3f4-5668-bb45-8d7fa4b278ca");
  EXPECT_EQ(omlox_uuid("fence", "dock"), "870e3c09-4c36-590a-90be-8bf178b22aa9");
  EXPECT_NE(omlox_uuid("trackable", "dock"), omlox_uuid("fence", "dock"));
}

TEST(ServerOmlox, RestServesProvidersTrackablesFencesAndLocationsInBothCrs) {
  Server server(omlox_config(true));
  server.start();
  const unsigned short port = server.http_port();
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", test::lab_line("T", 1.0, {3, 4, 1})).status, 200);
  server.drain();

  const json providers = get_json(port, "/v2/providers");
  ASSERT_EQ(providers.size(), 1u);
  EXPECT_EQ(providers[0]["id"], "T");
  EXPECT_EQ(providers[0]["type"], "uwb");

  const json local = get_json(port, "/v2/providers/T/location");
  EXPECT_EQ(local["crs"], "local");
  EXPECT_EQ(local["provider_id"], "T");
  EXPECT_EQ(local["provider_type"], "uwb");
  EXPECT_EQ(local["source"], "lab");
  EXPECT_EQ(local["position"]["type"], "Point");
  EXPECT_NEAR(local["position"]["coordinates"][0].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(local["position"]["coordinates"][1].get<double>(), 4.0, 1e-3);
  EXPECT_NEAR(local["position"]["coordinates"][2].get<double>(), 1.0, 1e-3);  // above the ground slab
  EXPECT_EQ(local["floor"], 0);
  EXPECT_EQ(local["elevation_ref"], "floor");
  EXPECT_TRUE(std::regex_match(local["timestamp_generated"].get<std::string>(), kIso)) << local.dump();
  EXPECT_TRUE(std::regex_match(local["timestamp_sent"].get<std::string>(), kIso));
  EXPECT_GT(local["accuracy"].get<double>(), 0.0);
  EXPECT_LT(local["accuracy"].get<double>(), 0.05);
  EXPECT_EQ(local["trackables"][0], omlox_uuid("trackable", "T"));

  const json wgs = get_json(port, "/v2/providers/T/location?crs=EPSG:4326");
  EXPECT_EQ(wgs["crs"], "EPSG:4326");
  EXPECT_EQ(wgs["elevation_ref"], "wgs84");
  const auto& c = wgs["position"]["coordinates"];
  EXPECT_NEAR((c[0].get<double>() - kLon) * m_per_deg_lon(kLat), 3.0, 2e-3);  // x east
  EXPECT_NEAR((c[1].get<double>() - kLat) * m_per_deg_lat(kLat), 4.0, 2e-3);  // y north
  EXPECT_NEAR(c[2].get<double>(), kHeight + 1.0, 2e-3);
  EXPECT_EQ(get_json(port, "/v2/providers/locations?crs=EPSG:4326").size(), 1u);

  const json trackables = get_json(port, "/v2/trackables");
  ASSERT_EQ(trackables.size(), 1u);
  const std::string id = trackables[0]["id"];
  EXPECT_TRUE(std::regex_match(id, kUuid5)) << id;
  EXPECT_EQ(trackables[0]["location_providers"][0], "T");
  EXPECT_EQ(get_json(port, "/v2/trackables/" + id + "/location")["provider_id"], "T");

  const json fences = get_json(port, "/v2/fences");
  ASSERT_EQ(fences.size(), 1u);
  EXPECT_EQ(fences[0]["name"], "dock");
  EXPECT_EQ(fences[0]["crs"], "local");
  EXPECT_EQ(fences[0]["zone_id"], "lab");
  const auto& ring = fences[0]["region"]["coordinates"][0];
  ASSERT_EQ(ring.size(), 5u);  // closed ring
  EXPECT_EQ(ring[0], ring[4]);
  EXPECT_DOUBLE_EQ(fences[0]["extrusion"].get<double>(), 3.0);
  const json fence_wgs =
      get_json(port, "/v2/fences/" + fences[0]["id"].get<std::string>() + "?crs=EPSG:4326");
  EXPECT_NEAR((fence_wgs["region"]["coordinates"][0][0][0].get<double>() - kLon) * m_per_deg_lon(kLat), 6.0,
              2e-3);

  // Errors are omlox error objects.
  const json missing = get_json(port, "/v2/providers/nobody", 404);
  EXPECT_EQ(missing["code"], 404);
  EXPECT_EQ(missing["type"], "not_found");
  EXPECT_EQ(get_json(port, "/v2/providers?crs=EPSG:25832", 400)["code"], 400);
  EXPECT_EQ(test::http_request(port, "POST", "/v2/fences", "{}").status, 405);
  EXPECT_EQ(get_json(port, "/v2/zones", 404)["code"], 404);
  server.stop();
}

TEST(ServerOmlox, WebSocketLocationUpdatesAndFenceEvents) {
  Server server(omlox_config(true));
  server.start();
  const unsigned short port = server.http_port();
  test::WsClient ws(port, "/v2/ws/socket");
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"event":"subscribe","topic":"location_updates","params":{"crs":"EPSG:4326"}})"));
  const json ack = json::parse(*ws.read(2000ms));
  EXPECT_EQ(ack["event"], "subscribed");
  EXPECT_EQ(ack["topic"], "location_updates");
  const int location_id = ack["subscription_id"];
  ASSERT_TRUE(ws.send(R"({"event":"subscribe","topic":"fence_events"})"));
  const json ack2 = json::parse(*ws.read(2000ms));
  EXPECT_EQ(ack2["event"], "subscribed");
  const int fence_id = ack2["subscription_id"];
  EXPECT_NE(location_id, fence_id);

  // Outside the dock, then inside: a location update each and one region_entry.
  test::http_request(port, "POST", "/api/ingest", test::lab_line("T", 1.0, {3, 4, 1}));
  test::http_request(port, "POST", "/api/ingest", test::lab_line("T", 2.0, {7.5, 7.5, 1}));
  int locations = 0, entries = 0;
  for (int i = 0; i < 3; ++i) {
    const auto m = ws.read(3000ms);
    ASSERT_TRUE(m) << "message " << i;
    const json j = json::parse(*m);
    EXPECT_EQ(j["event"], "message");
    ASSERT_EQ(j["payload"].size(), 1u);
    const json& item = j["payload"][0];
    if (j["topic"] == "location_updates") {
      EXPECT_EQ(j["subscription_id"], location_id);
      EXPECT_EQ(item["crs"], "EPSG:4326");
      EXPECT_NEAR(item["position"]["coordinates"][1].get<double>(), kLat, 1e-3);
      ++locations;
    } else {
      EXPECT_EQ(j["topic"], "fence_events");
      EXPECT_EQ(j["subscription_id"], fence_id);
      EXPECT_EQ(item["event_type"], "region_entry");
      EXPECT_EQ(item["fence_id"], omlox_uuid("fence", "dock"));
      EXPECT_EQ(item["provider_id"], "T");
      EXPECT_EQ(item["location"]["crs"], "local");
      ++entries;
    }
  }
  EXPECT_EQ(locations, 2);
  EXPECT_EQ(entries, 1);

  // Unsubscribed: no more location updates on this connection.
  ASSERT_TRUE(ws.send(fmt::format(R"({{"event":"unsubscribe","subscription_id":{}}})", location_id)));
  EXPECT_EQ(json::parse(*ws.read(2000ms))["event"], "unsubscribed");
  test::http_request(port, "POST", "/api/ingest", test::lab_line("T", 3.0, {7.6, 7.5, 1}));
  EXPECT_FALSE(ws.read(800ms).has_value());
  server.stop();
}

TEST(ServerOmlox, WebSocketErrorsAreOmloxErrorObjects) {
  ServerConfig c = omlox_config(false);
  c.token = "w";
  c.read_token = "r";
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  test::WsClient ws(port, "/v2/ws/socket");
  ASSERT_TRUE(ws.connected());
  const auto error_of = [&](const std::string& text) {
    EXPECT_TRUE(ws.send(text));
    const auto m = ws.read(2000ms);
    if (!m) return json{{"event", "none"}};
    return json::parse(*m);
  };
  json e = error_of(R"({"event":"subscribe","topic":"location_updates"})");
  EXPECT_EQ(e["event"], "error");
  EXPECT_EQ(e["code"], 10004);  // no token
  EXPECT_EQ(error_of(R"({"event":"subscribe","topic":"nothing","params":{"token":"r"}})")["code"], 10001);
  EXPECT_EQ(
      error_of(R"({"event":"subscribe","topic":"location_updates","params":{"crs":"EPSG:4326"}})")["code"],
      10002);  // no georeference
  EXPECT_EQ(
      error_of(R"({"event":"subscribe","topic":"location_updates","params":{"provider_id":"T"}})")["code"],
      10002);  // an unsupported filter is refused, not ignored
  EXPECT_EQ(error_of(R"({"event":"dance"})")["code"], 10000);
  EXPECT_EQ(error_of("not json")["code"], 10000);
  EXPECT_EQ(error_of(R"({"event":"unsubscribe","subscription_id":1})")["code"], 10003);
  EXPECT_EQ(error_of(R"({"event":"message","topic":"location_updates","payload":[]})")["code"], 10005);
  // The token given once (params.token) holds for the connection.
  const json ok = error_of(R"({"event":"subscribe","topic":"location_updates","params":{"token":"r"}})");
  EXPECT_EQ(ok["event"], "subscribed") << ok.dump();
  // REST: reads need a token; crs EPSG:4326 needs a georeference.
  EXPECT_EQ(test::http_get(port, "/v2/providers").status, 401);
  const auto r =
      test::http_request(port, "GET", "/v2/providers?crs=EPSG:4326", "", {{"Authorization", "Bearer r"}});
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_NE(r.body.find("georeference"), std::string::npos);
  server.stop();
}

}  // namespace
}  // namespace rtls::serve
