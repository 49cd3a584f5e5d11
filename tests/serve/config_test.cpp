#include "rtls/serve/config.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

const char* kGood = R"(
site:
  name: warehouse
  volume: {min: [0, 0, 0], max: [40, 20, 8]}
  floors: [{name: ground, z: 0}, {name: mezzanine, z: 3.5}]
  zones: [{name: dock, min: [0, 0, 0], max: [5, 20, 8]}]
anchors:
  - {id: A1, position: [0, 0, 3]}
  - {id: A2, position: [40, 0, 3]}
  - {id: A3, position: [40, 20, 3]}
  - {id: A4, position: [0, 20, 6]}
server: {listen: "127.0.0.1:9090", token: abc, instance: east}
ingest: {udp: "127.0.0.1:9000", window: 0.004, workers: 2}
mqtt: {host: 127.0.0.1, port: 1884, shard_count: 4, shards: [1, 3]}
history: {path: hist.db, retention: 3600}
alerts: {no_motion_after: 20, lost_after: 5}
pipelines:
  - {name: people, tags: ["FF*"], solver: robust, filter: ekf, motion: ca, smooth_lag: 0.5, learn_noise: false,
     confirm_epochs: 8}
  - {name: assets, tags: "*", solver: gn, filter: none, dims: 2, height: 1.0}
)";

TEST(ServerConfig, ReadsEveryPart) {
  const ServerConfig c = parse_config(kGood, "site.yaml", "/etc/rtls");
  EXPECT_EQ(c.site.name, "warehouse");
  ASSERT_EQ(c.site.floors.size(), 2u);
  EXPECT_EQ(c.site.floors[1].name, "mezzanine");
  EXPECT_EQ(c.site.floor_of(4.5), 1);
  EXPECT_EQ(c.site.floor_of(1.0), 0);
  EXPECT_EQ(c.site.floor_of(3.3), 1);  // within the floor tolerance below the slab
  EXPECT_EQ(c.site.zone_of({1, 1, 1}), "dock");
  EXPECT_EQ(c.site.anchors.size(), 4);
  EXPECT_EQ(c.listen, "127.0.0.1:9090");
  EXPECT_EQ(c.token, "abc");
  EXPECT_EQ(c.instance, "east");
  EXPECT_EQ(c.udp, "127.0.0.1:9000");
  EXPECT_DOUBLE_EQ(c.live.assembler.window, 0.004);
  EXPECT_TRUE(c.mqtt);
  EXPECT_EQ(c.mqtt_options.port, 1884);
  EXPECT_EQ(c.shards, (std::vector<int>{1, 3}));
  EXPECT_TRUE(c.history);
  EXPECT_EQ(c.history_options.path, std::filesystem::path("/etc/rtls/hist.db"));
  EXPECT_DOUBLE_EQ(c.alerts.lost_after, 5.0);
  ASSERT_EQ(c.pipelines.size(), 2u);
  EXPECT_EQ(c.pipelines[0].filter, track::FilterKind::kEkf);
  EXPECT_EQ(c.pipelines[0].tracker.motion, track::MotionKind::kConstantAcceleration);
  EXPECT_DOUBLE_EQ(c.pipelines[0].tracker.smooth_lag, 0.5);
  EXPECT_FALSE(c.pipelines[0].tracker.adaptive.enabled);
  EXPECT_TRUE(c.pipelines[0].tracker.confirm.enabled);
  EXPECT_EQ(c.pipelines[0].tracker.confirm.epochs, 8);
  EXPECT_DOUBLE_EQ(c.pipelines[1].tracker.smooth_lag, 0.0);
  EXPECT_TRUE(c.pipelines[1].tracker.adaptive.enabled);
  EXPECT_EQ(c.pipelines[1].solver, Method::kGn);
  EXPECT_FALSE(c.pipelines[1].filter.has_value());
  ASSERT_TRUE(c.pipelines[1].solve.fixed_height.has_value());
  EXPECT_DOUBLE_EQ(*c.pipelines[1].solve.fixed_height, 1.0);
}

TEST(ServerConfig, DefaultsWithoutOptionalParts) {
  const ServerConfig c =
      parse_config("anchors: [{id: a, position: [0, 0, 0]}, {id: b, position: [4, 3, 2]}]\n", "x.yaml", ".");
  EXPECT_EQ(c.listen, "127.0.0.1:8080");  // loopback unless told otherwise
  EXPECT_FALSE(c.mqtt);
  EXPECT_FALSE(c.history);
  ASSERT_EQ(c.pipelines.size(), 1u);
  EXPECT_EQ(c.pipelines[0].solver, Method::kConsensus);  // the EKF's validated (re)start
  EXPECT_TRUE(c.pipelines[0].tracker.confirm.enabled);
  EXPECT_EQ(c.site.floor_of(1.0), -1);
  EXPECT_EQ(c.site.min, Vec3(-1, -1, -1));  // the anchors' box grown by 1 m
  EXPECT_EQ(c.site.max, Vec3(5, 4, 3));
}

TEST(ServerConfig, HistoryPathNoneTurnsTheHistoryOffAsOnTheCommandLine) {
  const ServerConfig c = parse_config(
      "anchors: [{id: a, position: [0, 0, 0]}, {id: b, position: [4, 3, 2]}]\nhistory: {path: none}\n",
      "x.yaml", "/tmp/site");
  EXPECT_FALSE(c.history) << "path none must not create a database file named 'none'";
  const ServerConfig on = parse_config(
      "anchors: [{id: a, position: [0, 0, 0]}, {id: b, position: [4, 3, 2]}]\nhistory: {path: none.db}\n",
      "x.yaml", "/tmp/site");
  EXPECT_TRUE(on.history);
  EXPECT_EQ(on.history_options.path, std::filesystem::path("/tmp/site/none.db"));
}

void expect_error(const std::string& yaml, const std::string& fragment) {
  try {
    parse_config(yaml, "bad.yaml", ".");
    ADD_FAILURE() << "no error for: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(ServerConfig, ErrorsNameTheKeyAndTheProblem) {
  const std::string a = "anchors: [{id: a, position: [0, 0, 0]}]\n";
  expect_error("site: {name: x}\n", "no anchors");
  expect_error(a + "pipelines: [{filter: ekf2}]\n", "pipelines[0].filter: unknown value 'ekf2'");
  expect_error(a + "pipelines: [{solver: ekf}]\n", "pipelines[0].solver");
  expect_error(a + "pipelines: [{dims: 2}]\n", "height");
  expect_error(a + "pipelines: [{filter: none, smooth_lag: 0.5}]\n",
               "pipelines[0].smooth_lag: needs a filter");
  expect_error(a + "pipelines: [{smooth_lag: -1}]\n", "pipelines[0].smooth_lag");
  expect_error(a + "pipelines: [{confirm_epochs: 2.5}]\n",
               "pipelines[0].confirm_epochs: must be a whole number");
  expect_error(a + "mqtt: {shard_count: 2, shards: [2]}\n", "mqtt.shards[0]");
  expect_error(a + "serve: {}\n", "unknown key");
  expect_error(a + "site: {name: \"a/b\"}\n", "site.name");
  expect_error(a + "site: {floors: [3, 1]}\n", "floor heights must increase");
  expect_error("anchors: [{id: a, position: [0, 0]}]\n", "anchors[0].position");
  expect_error("anchors: [{id: a, position: [0, 0, 0]}, {id: a, position: [1, 0, 0]}]\n",
               "duplicate anchor id");
  expect_error("anchors: [\n", "bad.yaml");
}

TEST(ServerConfig, LoadsAnchorsFromACsvNextToTheFile) {
  const auto dir = test::scratch_dir("server_config");
  std::ofstream(dir / "anchors.csv") << "id,x,y,z\n1,0,0,2\n2,5,0,2\n3,5,5,2\n";
  std::ofstream(dir / "site.yaml") << "anchors_file: anchors.csv\nhistory: {path: h.db}\n";
  const ServerConfig c = load_config(dir / "site.yaml");
  EXPECT_EQ(c.site.anchors.size(), 3);
  EXPECT_EQ(c.history_options.path, dir / "h.db");
  EXPECT_THROW(load_config(dir / "missing.yaml"), ConfigError);
}

TEST(ServerConfig, HostPortIsSplitAndChecked) {
  HostPort hp = split_host_port("127.0.0.1:8080", "server.listen", -1, 0);
  EXPECT_EQ(hp.host, "127.0.0.1");
  EXPECT_EQ(hp.port, 8080);
  hp = split_host_port("[::1]:9000", "--target", -1, 1);
  EXPECT_EQ(hp.host, "::1");
  EXPECT_EQ(hp.port, 9000);
  hp = split_host_port("broker.site", "--mqtt", 1883, 1);  // the default port
  EXPECT_EQ(hp.host, "broker.site");
  EXPECT_EQ(hp.port, 1883);
  EXPECT_EQ(split_host_port("0.0.0.0:0", "server.listen", -1, 0).port, 0);
  auto message = [](const std::string& text, int default_port, int min_port) {
    try {
      split_host_port(text, "opt", default_port, min_port);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("127.0.0.1", -1, 0), "opt '127.0.0.1': expected host:port");
  EXPECT_NE(message("h:99999", -1, 0).find("opt 'h:99999': bad port"), std::string::npos);
  EXPECT_NE(message("h:0", 1883, 1).find("a port 1 … 65535"), std::string::npos);
  EXPECT_NE(message("h:8o", -1, 0).find("bad port"), std::string::npos);
  EXPECT_NE(message("h:", -1, 0).find("bad port"), std::string::npos);
  EXPECT_EQ(message(":80", -1, 0), "opt ':80': no host");
}

TEST(ServerConfig, LimitsQosAndSecrets) {
  const auto dir = test::scratch_dir("config-limits");
  std::ofstream(dir / "token") << "t0ken-from-file\n";
  const std::string yaml = R"(
anchors: [{id: a, position: [0, 0, 0]}]
server: {token_file: token, max_subscriptions: 50}
ingest: {udp: "0.0.0.0:9000", udp_allow: ["10.0.0.0/8", "fd00::/8"], udp_receive_buffer: 1048576,
         max_tags: 200, tag_timeout: 60, max_time_jump: 30}
mqtt: {qos: 1, max_outbound: 65536}
history: {path: h.db, max_lag: 0.5, max_queue: 1000}
)";
  const ServerConfig c = parse_config(yaml, "limits.yaml", dir);
  EXPECT_EQ(c.token, "t0ken-from-file");
  EXPECT_EQ(c.max_subscriptions, 50u);
  EXPECT_EQ(c.udp_allow, (std::vector<std::string>{"10.0.0.0/8", "fd00::/8"}));
  EXPECT_EQ(c.udp_receive_buffer, 1048576);
  EXPECT_EQ(c.live.max_tags, 200u);
  EXPECT_EQ(c.live.tag_timeout, 60.0);
  EXPECT_EQ(c.live.time.max_jump, 30.0);
  EXPECT_EQ(c.mqtt_options.qos, 1);
  EXPECT_EQ(c.mqtt_options.max_outbound, 65536u);
  EXPECT_EQ(c.history_options.max_lag, 0.5);
  EXPECT_EQ(c.history_options.max_queue, 1000u);

  const std::string a = "anchors: [{id: a, position: [0, 0, 0]}]\n";
  expect_error(a + "mqtt: {qos: 3}\n", "mqtt.qos: must be 0, 1 or 2");
  expect_error(a + "ingest: {udp_allow: [\"10.0.0.0/40\"]}\n", "ingest.udp_allow");
  expect_error(a + "server: {token_file: /nonexistent/token}\n", "server.token_file");
  expect_error(a + "server: {token: x, token_file: f}\n", "not both");
}

}  // namespace
}  // namespace rtls::serve
