// The server in this process, over real sockets: the demo end to end (WebSocket + REST, every
// firefighter with a floor), authentication, ingest over HTTP and UDP, hostile requests, alerts and a
// restart that keeps the history.
#include "rtls/serve/server.hpp"

#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "serve/lab_site.hpp"
#include "support/http_test_client.hpp"
#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

ServerConfig box_config() { return test::lab_config(2); }
Epoch exact_epoch(const std::string& tag, double t, const Vec3& p) { return test::lab_epoch(tag, t, p); }

std::string lines(const std::vector<Epoch>& epochs) {
  std::string s;
  const AnchorSet a = test::lab_box();
  for (const auto& e : epochs) s += encode_json(e, true, a) + "\n";
  return s;
}

TEST(Server, DemoStreamsEveryFirefighterWithFloorsOverWebSocketAndRest) {
  ServerConfig c = demo_config();
  c.demo_options.speed = 10.0;
  c.demo_options.duration = 120.0;
  c.listen = "127.0.0.1:0";
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();

  test::WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"subscribe": "*"})"));
  std::map<std::string, std::vector<json>> fixes;
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < until) {
    const auto m = ws.read(2000ms);
    ASSERT_TRUE(m.has_value()) << "no WebSocket message within 2 s";
    const json j = json::parse(*m);
    if (j["type"] == "fix") fixes[j["id"]].push_back(j);
    bool all = fixes.size() == 6;
    for (const auto& [id, f] : fixes) all = all && f.size() >= 40;
    if (all) break;
  }
  ASSERT_EQ(fixes.size(), 6u) << "every simulated firefighter streams fixes";
  int highest_ff3 = 0;
  for (const auto& [id, f] : fixes) {
    EXPECT_GE(f.size(), 40u) << id;
    for (const json& j : f) {
      ASSERT_TRUE(j["floor"].is_number_integer()) << j.dump();
      const int floor = j["floor"];
      EXPECT_EQ(floor, server.site().floor_of(j["z"].get<double>())) << j.dump();
      EXPECT_GE(floor, 0);
      EXPECT_LE(floor, 9);
      EXPECT_EQ(j["cov"].size(), 6u);
      EXPECT_GT(j["radius"].get<double>(), 0.0);
      EXPECT_EQ(j["method"], "kf");
      if (j["flags"].get<std::string>().find("coasted") == std::string::npos) {
        EXPECT_GE(j["anchors"].size(), 3u) << j.dump();
      } else {
        EXPECT_EQ(j["anchors"].size(), 0u) << "a coasted fix used no measurement";
      }
      if (id == "FF3") highest_ff3 = std::max(highest_ff3, floor);
    }
  }
  EXPECT_GE(highest_ff3, 2) << "FF3 climbs the stairwell";

  const auto tags = test::http_get(port, "/api/tags");
  ASSERT_EQ(tags.status, 200);
  const json t = json::parse(tags.body);
  ASSERT_EQ(t.size(), 6u);
  for (const json& j : t)
    for (const char* key : {"id", "t", "x", "y", "z", "floor"})
      EXPECT_TRUE(j.contains(key)) << key << " in " << j.dump();
  const json site = json::parse(test::http_get(port, "/api/site").body);
  EXPECT_EQ(site["name"], "fire-rescue");
  EXPECT_EQ(site["floors"].size(), 10u);
  const json anchors = json::parse(test::http_get(port, "/api/anchors").body);
  ASSERT_EQ(anchors.size(), 8u);
  for (const json& a : anchors) EXPECT_EQ(a["sync"], "ok") << a.dump();
  const json health = json::parse(test::http_get(port, "/api/health").body);
  EXPECT_GT(health["counters"]["fixes"].get<uint64_t>(), 200u);
  EXPECT_GT(health["counters"]["assembly"]["epochs"].get<uint64_t>(), 0u);
  EXPECT_EQ(health["counters"]["shed"].get<uint64_t>(), 0u);
  EXPECT_GT(health["latency"]["count"].get<uint64_t>(), 0u);
  const auto metrics = test::http_get(port, "/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(metrics.body.find("rtls_fixes_total "), std::string::npos);
  EXPECT_NE(metrics.body.find("rtls_fix_latency_seconds_bucket{le=\"+Inf\"}"), std::string::npos);
  server.stop();
}

TEST(Server, IngestOverHttpSolvesExactlyAndCountsBadLines) {
  Server server(box_config());
  server.start();
  const unsigned short port = server.http_port();
  const Vec3 p(3.0, 4.0, 1.2);
  std::string body = lines({exact_epoch("X", 1.0, p), exact_epoch("Y", 1.0, {6, 6, 4.0})});
  body += "{\"t\": 2, \"tag\": \"X\", \"type\": \"range\", \"anchor\": \"nope\", \"range\": 1}\n";
  body += "not json at all\n";
  const auto r = test::http_request(port, "POST", "/api/ingest", body);
  EXPECT_EQ(r.status, 200) << "partly accepted is not a bad request";
  const json j = json::parse(r.body);
  EXPECT_EQ(j["accepted"], 2);
  EXPECT_EQ(j["rejected"], 2);
  EXPECT_NE(j["first_error"].get<std::string>().find("line 3: "), std::string::npos) << r.body;
  EXPECT_NE(j["last_error"].get<std::string>().find("line 4: invalid JSON"), std::string::npos) << r.body;
  const auto none = test::http_request(port, "POST", "/api/ingest", "not json\n{\"t\": 1}\n");
  EXPECT_EQ(none.status, 400) << "nothing usable";
  EXPECT_EQ(json::parse(none.body)["accepted"], 0);
  server.drain();
  const auto x = test::http_get(port, "/api/tags/X");
  ASSERT_EQ(x.status, 200) << x.body;
  const json fx = json::parse(x.body);
  EXPECT_NEAR(fx["x"].get<double>(), 3.0, 1e-3);
  EXPECT_NEAR(fx["y"].get<double>(), 4.0, 1e-3);
  EXPECT_NEAR(fx["z"].get<double>(), 1.2, 1e-3);
  EXPECT_EQ(fx["floor"], 0);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/tags/Y").body)["floor"], 1);
  EXPECT_EQ(test::http_get(port, "/api/tags/Z").status, 404);
  const json health = json::parse(test::http_get(port, "/api/health").body);
  EXPECT_EQ(health["counters"]["http_ingest"]["unknown_anchor"], 1);
  EXPECT_EQ(health["counters"]["http_ingest"]["malformed"], 3);
}

TEST(Server, TokenGuardsTheApiAndSubscriptionsButNotTheView) {
  ServerConfig c = box_config();
  c.token = "s3cret";
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  const std::string body = lines({exact_epoch("X", 1.0, {3, 4, 1})});
  EXPECT_EQ(test::http_request(port, "POST", "/api/ingest", body).status, 401);
  EXPECT_EQ(test::http_request(port, "POST", "/api/ingest", body, {{"Authorization", "Bearer wrong"}}).status,
            401);
  EXPECT_EQ(
      test::http_request(port, "POST", "/api/ingest", body, {{"Authorization", "Bearer s3cret"}}).status,
      200);
  // Positions of people are not public: with a token every API call needs it, reads too.
  EXPECT_EQ(test::http_get(port, "/api/tags").status, 401);
  EXPECT_EQ(test::http_get(port, "/api/health").status, 401);
  EXPECT_EQ(test::http_get(port, "/metrics").status, 401);
  EXPECT_EQ(test::http_request(port, "GET", "/api/tags", "", {{"Authorization", "Bearer s3cret"}}).status,
            200);
  EXPECT_EQ(test::http_get(port, "/api/tags?token=s3cret").status, 401);  // URLs end up in logs
  EXPECT_EQ(test::http_get(port, "/").status, 200);                       // the view's files hold no data

  test::WsClient anonymous(port);
  ASSERT_TRUE(anonymous.send(R"({"subscribe": "*"})"));
  const auto refused = anonymous.read(2000ms);
  ASSERT_TRUE(refused);
  EXPECT_EQ(json::parse(*refused)["type"], "error");

  test::WsClient with_token(port);
  ASSERT_TRUE(with_token.send(R"({"subscribe": ["X"], "token": "s3cret"})"));
  std::this_thread::sleep_for(100ms);  // the subscription is handled before the next fix
  test::http_request(port, "POST", "/api/ingest", lines({exact_epoch("X", 2.0, {3, 4, 1})}),
                     {{"Authorization", "Bearer s3cret"}});
  const auto fix = with_token.read(3000ms);
  ASSERT_TRUE(fix);
  EXPECT_EQ(json::parse(*fix)["id"], "X");
}

TEST(Server, HostileRequestsAreRefusedAndTheServerKeepsServing) {
  ServerConfig c = box_config();
  c.max_request_bytes = 4096;
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  EXPECT_EQ(test::http_request(port, "POST", "/api/ingest", std::string(10000, 'x')).status, 413);
  EXPECT_EQ(test::http_get(port, "/api/nothing").status, 404);
  EXPECT_EQ(test::http_get(port, "/../../etc/passwd").status, 404);
  EXPECT_EQ(test::http_get(port, "/node_modules/playwright-core/package.json").status, 404);
  EXPECT_EQ(test::http_get(port, "/package-lock.json").status, 404);
  EXPECT_EQ(test::http_get(port, "/.git/config").status, 404);
  EXPECT_EQ(test::http_get(port, "/api/history?from=abc").status, 404);  // no history configured
  EXPECT_EQ(test::http_request(port, "DELETE", "/api/tags").status, 405);
  {  // raw garbage on the socket
    const std::string junk = "\x16\x03\x01\x02\x00 GARBAGE\r\n\r\n\r\n";
    EXPECT_NE(test::tcp_exchange(port, junk).find("400"), std::string::npos);
  }
  test::WsClient ws(port);
  ASSERT_TRUE(ws.send("{\"subscribe\": 42}"));
  const auto err = ws.read(2000ms);
  ASSERT_TRUE(err);
  EXPECT_EQ(json::parse(*err)["type"], "error");
  EXPECT_EQ(test::http_get(port, "/api/tags").status, 200);  // still serving
  const json health = json::parse(test::http_get(port, "/api/health").body);
  EXPECT_GE(health["counters"]["http"]["too_large"].get<int>(), 1);
  EXPECT_GE(health["counters"]["http"]["bad_requests"].get<int>(), 1);
  EXPECT_GE(health["counters"]["http"]["ws_rejected"].get<int>(), 1);
}

TEST(Server, BeyondLoopbackNeedsATokenAndUdpSourcesCanBeRestricted) {
  ServerConfig open = box_config();
  open.listen = "0.0.0.0:0";
  try {
    Server refused(open);
    ADD_FAILURE() << "bound 0.0.0.0 without a token";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("token"), std::string::npos) << e.what();
  }
  ServerConfig c = box_config();
  c.udp = "127.0.0.1:0";
  c.udp_allow = {"10.0.0.0/8"};  // the test sends from 127.0.0.1: not allowed
  Server server(c);
  server.start();
  std::vector<uint8_t> dgram;
  begin_binary(dgram);
  ASSERT_TRUE(append_binary(dgram, exact_epoch("U", 1.0, {2, 3, 1}), true));
  end_binary(dgram);
  for (int k = 0; k < 3; ++k) test::udp_send(server.udp_port(), dgram);
  json health;
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(20ms);
    health = json::parse(test::http_get(server.http_port(), "/api/health").body);
    if (health["counters"]["udp"]["denied"] == 3) break;
  }
  EXPECT_EQ(health["counters"]["udp"]["denied"], 3);
  EXPECT_EQ(health["counters"]["udp"]["datagrams"], 0);
  EXPECT_TRUE(json::parse(test::http_get(server.http_port(), "/api/tags").body).empty());
}

TEST(Server, UdpBinaryIngest) {
  ServerConfig c = box_config();
  c.udp = "127.0.0.1:0";
  Server server(c);
  server.start();
  ASSERT_NE(server.udp_port(), 0);
  std::vector<uint8_t> dgram;
  begin_binary(dgram);
  const AnchorSet a = test::lab_box();
  for (int k = 0; k < 10; ++k)
    ASSERT_TRUE(append_binary(dgram, exact_epoch("U" + std::to_string(k), 1.0, {2.0 + k * 0.5, 3, 1}), true));
  end_binary(dgram);
  test::udp_send(server.udp_port(), dgram);
  test::udp_send(server.udp_port(), std::string("garbage"));
  json tags;
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(50ms);
    tags = json::parse(test::http_get(server.http_port(), "/api/tags").body);
    if (tags.size() == 10) break;
  }
  ASSERT_EQ(tags.size(), 10u);
  for (const json& t : tags) {
    const int k = std::stoi(t["id"].get<std::string>().substr(1));
    EXPECT_NEAR(t["x"].get<double>(), 2.0 + k * 0.5, 1e-3);
  }
  const json health = json::parse(test::http_get(server.http_port(), "/api/health").body);
  EXPECT_EQ(health["counters"]["udp"]["datagrams"], 2);
  EXPECT_EQ(health["counters"]["udp"]["unrecognised"], 1);
}

TEST(Server, AlertsForATagThatStopsMovingAndOneThatStopsReporting) {
  ServerConfig c = box_config();
  c.alerts.no_motion_after = 2.0;
  c.alerts.lost_after = 3.0;
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  test::WsClient ws(port);
  ASSERT_TRUE(ws.send(R"({"subscribe": ["nobody"]})"));  // alerts reach every subscriber
  std::vector<Epoch> epochs;
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.1 * k;
    epochs.push_back(exact_epoch("still", t, {5, 5, 1}));
    epochs.push_back(exact_epoch("walker", t, {1 + 0.15 * k, 2, 1}));
    if (t <= 1.0) epochs.push_back(exact_epoch("silent", t, {3, 3, 1}));
  }
  ASSERT_EQ(test::http_request(port, "POST", "/api/ingest", lines(epochs)).status, 200);
  server.drain();
  std::set<std::pair<std::string, std::string>> seen;
  for (int i = 0; i < 10 && seen.size() < 2; ++i) {
    const auto m = ws.read(1000ms);
    if (!m) break;
    const json j = json::parse(*m);
    if (j["type"] == "alert" && j["active"] == true)
      seen.insert({j["kind"].get<std::string>(), j["id"].get<std::string>()});
  }
  EXPECT_TRUE(seen.count({"no_motion", "still"}));
  EXPECT_TRUE(seen.count({"lost", "silent"}));
  EXPECT_FALSE(seen.count({"no_motion", "walker"}));
  const json alerts = json::parse(test::http_get(port, "/api/alerts").body);
  EXPECT_EQ(alerts.size(), 2u) << alerts.dump();
}

TEST(Server, ARestartKeepsTheHistoryAndTheLatestPositions) {
  const auto dir = test::scratch_dir("server_restart");
  ServerConfig c = box_config();
  c.history = true;
  c.history_options.path = dir / "history.db";
  std::vector<Epoch> epochs;
  for (int k = 0; k < 20; ++k) epochs.push_back(exact_epoch("H", 10.0 + k, {1 + 0.2 * k, 2, 1}));
  {
    Server server(c);
    server.start();
    ASSERT_EQ(test::http_request(server.http_port(), "POST", "/api/ingest", lines(epochs)).status, 200);
    server.drain();
    server.stop();
  }
  Server again(c);
  again.start();
  const unsigned short port = again.http_port();
  const json latest = json::parse(test::http_get(port, "/api/tags/H").body);
  EXPECT_NEAR(latest["t"].get<double>(), 29.0, 1e-6);
  EXPECT_NEAR(latest["x"].get<double>(), 1 + 0.2 * 19, 1e-3);
  const json h = json::parse(test::http_get(port, "/api/history?tag=H&from=12&to=15").body);
  ASSERT_EQ(h.size(), 4u);
  EXPECT_NEAR(h[0]["t"].get<double>(), 12.0, 1e-6);
  EXPECT_EQ(test::http_get(port, "/api/history?limit=0").status, 400);
  EXPECT_EQ(json::parse(test::http_get(port, "/api/history?limit=5").body).size(), 5u);
}

}  // namespace
}  // namespace rtls::serve
