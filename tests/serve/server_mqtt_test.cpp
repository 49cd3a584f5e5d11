// Scale past one machine: two server instances share one real Mosquitto broker, each owning half of
// the ingest shards; every tag is handled by exactly one of them. And MQTT credentials.
#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"
#include "support/http_test_client.hpp"
#include "support/mosquitto_broker.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

AnchorSet four_anchors() {
  return AnchorSet({{"A0", {0, 0, 0.5}}, {"A1", {10, 0, 2.5}}, {"A2", {10, 10, 0.5}}, {"A3", {0, 10, 2.5}}});
}

ServerConfig instance(const std::string& name, int port, std::vector<int> shards) {
  ServerConfig c;
  c.site.name = "lab";
  c.site.anchors = four_anchors();
  c.listen = "127.0.0.1:0";
  c.instance = name;
  c.mqtt = true;
  c.mqtt_options.port = port;
  c.shard_count = 4;
  c.shards = std::move(shards);
  engine::PipelineSpec p;
  p.solver = Method::kGn;
  p.filter.reset();
  c.pipelines = {p};
  return c;
}

Epoch epoch_of(const std::string& tag, double t) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  const Vec3 p(2 + static_cast<double>(std::hash<std::string>{}(tag) % 60) * 0.1, 5, 1.0);
  const AnchorSet a = four_anchors();
  for (int i = 0; i < a.size(); ++i) e.ranges.push_back({i, (p - a.position(i)).norm(), 0.01});
  return e;
}

TEST(ServerMqtt, TwoInstancesOnOneBrokerHandleEveryTagExactlyOnce) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("server_two_instances");
  Server a(instance("east", broker.port(), {0, 1}));
  Server b(instance("west", broker.port(), {2, 3}));
  a.start();
  b.start();

  std::mutex m;
  std::map<std::string, std::set<std::string>> handled_by;  // tag → instances that published it
  std::map<std::string, int> count;
  MqttOptions o;
  o.port = broker.port();
  MqttClient dashboard(o, [&](std::string_view, std::string_view payload) {
    const json j = json::parse(payload, nullptr, false);
    if (j.is_discarded() || j["type"] != "fix") return;
    std::lock_guard lock(m);
    handled_by[j["id"]].insert(j["instance"]);
    ++count[j["id"]];
  });
  dashboard.subscribe("rtls/lab/tags/+/position");
  ASSERT_TRUE(dashboard.wait_connected(5.0));
  MqttClient gateway(o, nullptr);
  ASSERT_TRUE(gateway.wait_connected(5.0));
  std::this_thread::sleep_for(300ms);  // both servers' subscriptions are in place

  constexpr int kTags = 40, kRounds = 5;
  const AnchorSet anchors = four_anchors();
  for (int k = 0; k < kRounds; ++k)
    for (int i = 0; i < kTags; ++i) {
      const std::string tag = "tag" + std::to_string(i);
      ASSERT_TRUE(gateway.publish(ingest_topic("lab", ingest_shard(tag, 4), false),
                                  encode_json(epoch_of(tag, 1.0 + k), true, anchors)));
    }
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(50ms);
    std::lock_guard lock(m);
    int total = 0;
    for (const auto& [t, n] : count) total += n;
    if (total >= kTags * kRounds) break;
  }
  std::lock_guard lock(m);
  ASSERT_EQ(handled_by.size(), static_cast<size_t>(kTags));
  std::set<std::string> instances;
  for (const auto& [tag, by] : handled_by) {
    EXPECT_EQ(by.size(), 1u) << tag << " handled by more than one instance";
    EXPECT_EQ(count[tag], kRounds) << tag;
    const std::string expected = ingest_shard(tag, 4) < 2 ? "east" : "west";
    EXPECT_EQ(*by.begin(), expected) << tag;
    instances.insert(*by.begin());
  }
  EXPECT_EQ(instances.size(), 2u) << "both instances took part";
  const json ta = json::parse(test::http_get(a.http_port(), "/api/tags").body);
  const json tb = json::parse(test::http_get(b.http_port(), "/api/tags").body);
  EXPECT_EQ(ta.size() + tb.size(), static_cast<size_t>(kTags));
}

TEST(ServerMqtt, CredentialsAreUsedAndAWrongPasswordIsReported) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("server_mqtt_auth", {{{"rtls", "pa55"}}});
  ServerConfig good = instance("good", broker.port(), {0, 1, 2, 3});
  good.mqtt_options.username = "rtls";
  good.mqtt_options.password = "pa55";
  ServerConfig bad = good;
  bad.instance = "bad";
  bad.mqtt_options.password = "wrong";
  Server g(good), w(bad);
  g.start();
  w.start();
  bool ok = false;
  json hw;
  for (int i = 0; i < 60 && !ok; ++i) {
    std::this_thread::sleep_for(100ms);
    ok = json::parse(test::http_get(g.http_port(), "/api/health").body)["counters"]["mqtt"]["connected"] ==
         true;
  }
  EXPECT_TRUE(ok);
  hw = json::parse(test::http_get(w.http_port(), "/api/health").body);
  EXPECT_EQ(hw["counters"]["mqtt"]["connected"], false);
}

}  // namespace
}  // namespace rtls::serve
