// Zones end to end against the real server: a zone PUT at run time, exact fixes ingested over HTTP,
// and the enter / dwell / exit events in /api/events (SQLite), on a WebSocket and on a real
// Mosquitto broker, with `zones` in the fixes; bad bodies, deletion, and a tag that goes lost.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"
#include "serve/lab_site.hpp"
#include "support/http_test_client.hpp"
#include "support/mosquitto_broker.hpp"
#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

ServerConfig zone_config(const std::string& name) {
  ServerConfig c = test::lab_config(2);
  c.history = true;
  c.history_options.path = test::scratch_dir(name) / "history.db";
  std::filesystem::remove(c.history_options.path);
  return c;
}

std::string line(const std::string& tag, double t, const Vec3& p) { return test::lab_line(tag, t, p); }

// Polls until `n` events match (the event writer commits on its own thread), at most 10 s.
json events(unsigned short port, const std::string& query, size_t n) {
  json j;
  for (int k = 0; k < 200; ++k) {
    j = json::parse(test::http_get(port, "/api/events" + query).body);
    if (j.size() >= n) break;
    std::this_thread::sleep_for(50ms);
  }
  return j;
}

std::vector<std::string> names(const json& zones) { return zones.get<std::vector<std::string>>(); }

TEST(ServerZones, ZonePutAtRunTimeGivesEventsInHistoryWebSocketAndMqttAndZonesInFixes) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("server_zones");
  ServerConfig c = zone_config("server_zones");
  c.mqtt = true;
  c.mqtt_options.port = broker.port();
  c.mqtt_subscribe = false;
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();

  EXPECT_EQ(json::parse(test::http_get(port, "/api/zones").body), json::array());
  const std::string dock =
      R"({"polygon": [[2, 2], [6, 2], [6, 6], [4, 7], [2, 6]], "z": [0, 3], "dwell": 2})";
  const auto put = test::http_request(port, "PUT", "/api/zones/dock", dock);
  ASSERT_EQ(put.status, 201) << put.body;
  const json zone = json::parse(put.body);
  EXPECT_EQ(zone["name"], "dock");
  EXPECT_EQ(zone["polygon"], json::parse("[[2, 2], [6, 2], [6, 6], [4, 7], [2, 6]]"));
  EXPECT_EQ(zone["z"], json::parse("[0, 3]"));
  EXPECT_EQ(zone["dwell"], 2.0);
  EXPECT_EQ(zone["floor"], nullptr);
  EXPECT_EQ(test::http_request(port, "PUT", "/api/zones/dock", dock).status, 200);  // replaced, same shape
  const json zones = json::parse(test::http_get(port, "/api/zones").body);
  ASSERT_EQ(zones.size(), 1u);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/site").body)["zones"], zones);
  EXPECT_EQ(test::http_get(port, "/api/zones/dock").status, 200);
  EXPECT_EQ(test::http_get(port, "/api/zones/none").status, 404);

  std::mutex m;
  std::vector<json> mqtt_events;
  std::map<double, std::vector<std::string>> mqtt_fix_zones;
  MqttOptions o;
  o.port = broker.port();
  MqttClient dashboard(o, [&](std::string_view topic, std::string_view payload) {
    const json j = json::parse(payload);
    std::lock_guard lock(m);
    if (topic == "rtls/lab/tags/W/events") mqtt_events.push_back(j);
    if (topic == "rtls/lab/tags/W/position") mqtt_fix_zones[j["t"]] = names(j["zones"]);
  });
  dashboard.subscribe("rtls/lab/tags/+/events");
  dashboard.subscribe("rtls/lab/tags/+/position");
  ASSERT_TRUE(dashboard.wait_connected(5.0));
  bool server_connected = false;  // the server's own client publishes nothing before its CONNACK
  for (int k = 0; k < 100 && !server_connected; ++k) {
    server_connected = json::parse(test::http_get(port, "/api/health").body)["counters"]["mqtt"]["connected"];
    if (!server_connected) std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(server_connected);
  test::WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"subscribe": ["W"]})"));
  std::this_thread::sleep_for(300ms);  // the subscription is in place

  // W: outside, four fixes inside (dwell 2 s: at t = 4), then out beyond the 0.5 m margin: the third
  // fix out is the exit (t = 8). S stays inside.
  std::string body = line("W", 1, {1, 4, 1}) + line("S", 1, {3, 3, 1});
  for (int t = 2; t <= 5; ++t) body += line("W", t, {4, 4, 1});
  body += line("S", 2, {3, 3, 1});
  for (int t = 6; t <= 8; ++t) body += line("W", t, {8, 4, 1});
  const auto ingest = test::http_request(port, "POST", "/api/ingest", body);
  ASSERT_EQ(ingest.status, 200) << ingest.body;
  server.drain();

  const json w = events(port, "?tag=W", 3);
  ASSERT_EQ(w.size(), 3u) << w.dump();
  EXPECT_EQ(w[0]["event"], "enter");
  EXPECT_EQ(w[1]["event"], "dwell");
  EXPECT_EQ(w[2]["event"], "exit");
  EXPECT_EQ(w[2]["reason"], "left");
  EXPECT_EQ(w[0]["reason"], nullptr);
  const double ts[3] = {2, 4, 8};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(w[k]["type"], "zone_event");
    EXPECT_EQ(w[k]["tag"], "W");
    EXPECT_EQ(w[k]["zone"], "dock");
    EXPECT_NEAR(w[k]["t"].get<double>(), ts[k], 1e-6);
    EXPECT_NEAR(w[k]["since"].get<double>(), 2.0, 1e-6);
    EXPECT_EQ(w[k]["floor"], 0);
    EXPECT_EQ(w[k]["instance"], "main");
  }
  EXPECT_NEAR(w[0]["position"][0].get<double>(), 4.0, 1e-3);
  EXPECT_NEAR(w[2]["position"][0].get<double>(), 8.0, 1e-3);
  const json s = events(port, "?tag=S", 1);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["event"], "enter");
  EXPECT_NEAR(s[0]["t"].get<double>(), 1.0, 1e-6);
  const json later = events(port, "?zone=dock&since=3&until=10", 2);
  ASSERT_EQ(later.size(), 2u);
  EXPECT_EQ(later[0]["event"], "dwell");
  EXPECT_EQ(later[1]["event"], "exit");
  const json first = events(port, "?limit=1", 1);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0]["tag"], "S");
  const json counted = json::parse(test::http_get(port, "/api/health").body)["counters"]["zone_events"];
  EXPECT_EQ(counted["zones"], 1);
  EXPECT_EQ(counted["queued"], 4);  // W: enter, dwell, exit; S: enter
  EXPECT_EQ(counted["shed"], 0);
  EXPECT_EQ(counted["errors"], 0);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/events?zone=nowhere").body), json::array());
  EXPECT_EQ(test::http_get(port, "/api/events?limit=0").status, 400);
  EXPECT_EQ(test::http_get(port, "/api/events?since=soon").status, 400);

  // WebSocket: W's fixes with their zones, and its three events after the fixes that decided them.
  std::map<double, std::vector<std::string>> ws_fix_zones;
  std::vector<json> ws_events;
  while (ws_events.size() < 3 || ws_fix_zones.size() < 8) {
    const auto msg = ws.read(3000ms);
    ASSERT_TRUE(msg.has_value()) << "WebSocket: " << ws_events.size() << " events, " << ws_fix_zones.size()
                                 << " fixes";
    const json j = json::parse(*msg);
    ASSERT_EQ(j.value("id", j.value("tag", "")), "W") << "subscribed to W only: " << j.dump();
    if (j["type"] == "fix") {
      ws_fix_zones[j["t"]] = names(j["zones"]);
    } else if (j["type"] == "zone_event") {
      EXPECT_TRUE(ws_fix_zones.count(j["t"])) << "the fix comes before its event";
      ws_events.push_back(j);
    }
  }
  const std::map<double, std::vector<std::string>> expected{{1, {}},       {2, {"dock"}}, {3, {"dock"}},
                                                            {4, {"dock"}}, {5, {"dock"}}, {6, {"dock"}},
                                                            {7, {"dock"}}, {8, {}}};
  EXPECT_EQ(ws_fix_zones, expected);
  ASSERT_EQ(ws_events.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(ws_events[k]["event"], w[k]["event"]);
    EXPECT_EQ(ws_events[k]["t"], w[k]["t"]);
    EXPECT_EQ(ws_events[k]["position"], w[k]["position"]);
  }

  // MQTT: the same events on rtls/<site>/tags/<tag>/events and the zones in the fixes.
  for (int k = 0; k < 100; ++k) {
    {
      std::lock_guard lock(m);
      if (mqtt_events.size() >= 3 && mqtt_fix_zones.size() >= 8) break;
    }
    std::this_thread::sleep_for(50ms);
  }
  {
    std::lock_guard lock(m);
    ASSERT_EQ(mqtt_events.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(mqtt_events[k], ws_events[k]);
    EXPECT_EQ(mqtt_fix_zones, expected);
  }

  // REST: the latest fixes carry their zones too.
  EXPECT_EQ(names(json::parse(test::http_get(port, "/api/tags/S").body)["zones"]),
            std::vector<std::string>{"dock"});
  EXPECT_EQ(names(json::parse(test::http_get(port, "/api/tags/W").body)["zones"]),
            std::vector<std::string>{});
  for (const json& t : json::parse(test::http_get(port, "/api/tags").body))
    EXPECT_EQ(t["zones"].size(), t["id"] == "S" ? 1u : 0u) << t.dump();

  // Deleting the zone takes S out of it, saying why.
  const auto del = test::http_request(port, "DELETE", "/api/zones/dock");
  ASSERT_EQ(del.status, 200) << del.body;
  EXPECT_EQ(json::parse(del.body)["exited"], json::parse(R"(["S"])"));
  const json s2 = events(port, "?tag=S", 2);
  ASSERT_EQ(s2.size(), 2u);
  EXPECT_EQ(s2[1]["event"], "exit");
  EXPECT_EQ(s2[1]["reason"], "deleted");
  EXPECT_EQ(test::http_request(port, "DELETE", "/api/zones/dock").status, 404);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/zones").body), json::array());
  EXPECT_EQ(names(json::parse(test::http_get(port, "/api/tags/S").body)["zones"]),
            std::vector<std::string>{});
  server.stop();
}

// What a bad body gets: 400 with the field named.
TEST(ServerZones, BadZoneBodiesAre400NamingTheField) {
  ServerConfig c = zone_config("server_zones_bad");
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  auto field = [&](const std::string& body) {
    const auto r = test::http_request(port, "PUT", "/api/zones/a", body);
    EXPECT_EQ(r.status, 400) << body << " → " << r.body;
    const json j = json::parse(r.body, nullptr, false);
    return j.is_object() && j.contains("field")
               ? j["field"].get<std::string>() + " | " + j["error"].get<std::string>()
               : r.body;
  };
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, 0]]}"),
            "polygon | polygon: needs at least 3 vertices [[x, y], ...]");
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, \"x\"], [0, 1]]}"),
            "polygon[1] | polygon[1]: expected a number");
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, 0], [0, 1]], \"floor\": \"roof\"}"),
            "floor | floor: unknown floor 'roof' (floors: ground, first)");
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, 0], [0, 1]], \"floor\": 1, \"z\": [0, 1]}"),
            "floor | floor: give floor or z, not both");
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, 0], [0, 1]], \"dwell\": -1}"),
            "dwell | dwell: must be 0 … 1e9 s");
  EXPECT_EQ(field("{\"polygon\": [[0, 0], [1, 0], [0, 1]], \"colour\": 1}"),
            "colour | colour: unknown field (expected one of: name, polygon, floor, z, dwell, min, max)");
  EXPECT_EQ(field("{\"name\": \"b\", \"polygon\": [[0, 0], [1, 0], [0, 1]]}"),
            "name | name: must be the name in the path");
  EXPECT_EQ(field("[1, 2]"), "body | body: expected a JSON object {\"polygon\": [[x, y], ...], ...}");
  EXPECT_EQ(field("{oops"), "body | body: not valid JSON");
  // a floor zone by index and the old box form are fine
  const auto upstairs = test::http_request(port, "PUT", "/api/zones/up",
                                           R"({"polygon": [[0, 0], [1, 0], [0, 1]], "floor": 1})");
  ASSERT_EQ(upstairs.status, 201) << upstairs.body;
  EXPECT_EQ(json::parse(upstairs.body)["floor_name"], "first");
  EXPECT_NEAR(json::parse(upstairs.body)["z"][0].get<double>(), 2.7, 1e-12);  // the slab less the tolerance
  EXPECT_EQ(json::parse(upstairs.body)["z"][1], nullptr);
  EXPECT_EQ(test::http_request(port, "PUT", "/api/zones/b", R"({"min": [0, 0, 0], "max": [1, 1, 1]})").status,
            201);
  EXPECT_EQ(test::http_request(port, "POST", "/api/zones/b", "{}").status, 405);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/zones").body).size(), 2u);
  server.stop();
}

TEST(ServerZones, ChangingZonesNeedsTheToken) {
  ServerConfig c = zone_config("server_zones_token");
  c.token = "zone-secret";
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  const std::string body = R"({"polygon": [[0, 0], [1, 0], [0, 1]]})";
  EXPECT_EQ(test::http_request(port, "PUT", "/api/zones/a", body).status, 401);
  EXPECT_EQ(
      test::http_request(port, "PUT", "/api/zones/a", body, {{"Authorization", "Bearer zone-secret"}}).status,
      201);
  EXPECT_EQ(test::http_request(port, "DELETE", "/api/zones/a").status, 401);
  EXPECT_EQ(test::http_request(port, "DELETE", "/api/zones/a", "", {{"Authorization", "Bearer zone-secret"}})
                .status,
            200);
  server.stop();
}

// A tag that goes silent inside a zone leaves it with reason "lost" when its lost alert starts, at the
// alert's site time, from its last position; its next fix inside enters again.
TEST(ServerZones, ALostTagExitsWithReasonLost) {
  ServerConfig c = zone_config("server_zones_lost");
  c.alerts.lost_after = 2.0;
  c.site.zones = {Zone::box("dock", {2, 2, 0}, {6, 6, 3})};
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", line("L", 1, {3, 3, 1})).status, 200);
  server.drain();
  // Another tag moves the site clock on to t = 10: L has been silent for 9 s.
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", line("K", 10, {8, 8, 1})).status, 200);
  server.drain();
  const json l = events(port, "?tag=L", 2);
  ASSERT_EQ(l.size(), 2u) << l.dump();
  EXPECT_EQ(l[0]["event"], "enter");
  EXPECT_EQ(l[1]["event"], "exit");
  EXPECT_EQ(l[1]["reason"], "lost");
  EXPECT_NEAR(l[1]["t"].get<double>(), 10.0, 1e-6);
  EXPECT_NEAR(l[1]["since"].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(l[1]["position"][0].get<double>(), 3.0, 1e-3);
  EXPECT_EQ(names(json::parse(test::http_get(port, "/api/tags/L").body)["zones"]),
            std::vector<std::string>{});
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", line("L", 11, {3, 3, 1})).status, 200);
  server.drain();
  const json back = events(port, "?tag=L", 3);
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[2]["event"], "enter");
  EXPECT_NEAR(back[2]["t"].get<double>(), 11.0, 1e-6);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/events?tag=K").body), json::array());
  server.stop();
}

}  // namespace
}  // namespace rtls::serve
