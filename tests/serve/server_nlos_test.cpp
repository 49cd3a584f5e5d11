// NLOS identification in the running server: a pipeline of the site YAML names a model and a
// mitigation; measurements that come with receive diagnostics (JSON `diag`, over HTTP and MQTT) are
// classified and each fix says what was judged NLOS and down-weighted — over REST, WebSocket and
// MQTT alike; a tag without diagnostics is still solved, and the server notes it once.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "rtls/nlos/model_file.hpp"
#include "rtls/serve/mqtt.hpp"
#include "rtls/serve/server.hpp"
#include "serve/lab_site.hpp"
#include "support/http_test_client.hpp"
#include "support/mosquitto_broker.hpp"
#include "support/nlos_fixtures.hpp"
#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

LinkDiagnostics registers(int anchor, bool los) { return test::link_registers(anchor, los); }

const Vec3 kTruth(3.0, 4.0, 1.2);

// Ranges to every anchor; the one to A2 is 1.5 m long behind an obstacle, and its registers show it.
Epoch blocked_epoch(const std::string& tag, double t, bool diagnostics) {
  Epoch e;
  e.tag = tag;
  e.t = t;
  const AnchorSet a = test::lab_box();
  for (int i = 0; i < a.size(); ++i) {
    e.ranges.push_back({i, (kTruth - a.position(i)).norm() + (i == 2 ? 1.5 : 0.0), 0.05});
    if (diagnostics) e.diagnostics.push_back(registers(i, i != 2));
  }
  return e;
}

// A site YAML whose one pipeline runs the power-threshold model written next to it.
std::filesystem::path write_site(const std::string& name, const std::string& extra_nlos = "",
                                 int mqtt_port = 0) {
  const auto dir = test::scratch_dir(name);
  nlos::save_model(*test::threshold_model(), dir / "threshold.json");
  std::ofstream y(dir / "site.yaml");
  y << "site: {name: lab}\n"
       "anchors:\n";
  const AnchorSet a = test::lab_box();
  for (int i = 0; i < a.size(); ++i)
    y << "  - {id: " << a[i].id << ", position: [" << a[i].position.x() << ", " << a[i].position.y() << ", "
      << a[i].position.z() << "]}\n";
  y << "server: {listen: '127.0.0.1:0'}\n";
  if (mqtt_port > 0) y << "mqtt: {host: 127.0.0.1, port: " << mqtt_port << "}\n";
  y << "pipelines:\n"
       "  - name: blocked-aware\n"
       "    solver: gn\n"
       "    filter: none\n"
       "    nlos: {model: threshold.json, mitigation: weight" +
           extra_nlos + "}\n";
  return dir / "site.yaml";
}

void expect_judged_fix(const json& f) {
  ASSERT_TRUE(f.contains("channel")) << f.dump();
  const json& c = f["channel"];
  EXPECT_EQ(c["judged"], 5);
  EXPECT_EQ(c["nlos"], 1);
  EXPECT_EQ(c["mp"], 0);
  EXPECT_EQ(c["down_weighted"], 1);
  EXPECT_EQ(c["without_diagnostics"], 0);
  ASSERT_EQ(c["links"].size(), 5u);
  for (const json& l : c["links"]) EXPECT_EQ(l["class"], l["anchor"] == "A2" ? "nlos" : "los") << l.dump();
  EXPECT_NE(f["flags"].get<std::string>().find("nlos"), std::string::npos) << f.dump();
  const Vec3 p(f["x"].get<double>(), f["y"].get<double>(), f["z"].get<double>());
  EXPECT_LT((p - kTruth).norm(), 0.1) << "the blocked range is down-weighted: " << f.dump();
}

TEST(ServerNlos, FixesSayWhatWasJudgedOverRestAndWebSocket) {
  Server server(load_config(write_site("server_nlos_rest")));
  server.start();
  const unsigned short port = server.http_port();
  test::WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"subscribe": "*"})"));
  std::this_thread::sleep_for(100ms);

  const AnchorSet a = test::lab_box();
  const std::string body = encode_json(blocked_epoch("X", 1.0, true), true, a) + "\n" +
                           encode_json(blocked_epoch("Y", 1.0, false), true, a) + "\n";
  const auto r = test::http_request(port, "POST", "/api/ingest", body);
  EXPECT_EQ(r.status, 200) << r.body;
  server.drain();

  std::map<std::string, json> fixes;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (fixes.size() < 2 && std::chrono::steady_clock::now() < until) {
    const auto m = ws.read(1000ms);
    if (!m) continue;
    const json j = json::parse(*m);
    if (j["type"] == "fix") fixes[j["id"]] = j;
  }
  ASSERT_EQ(fixes.size(), 2u);
  expect_judged_fix(fixes["X"]);
  const json& y = fixes["Y"]["channel"];
  EXPECT_EQ(y["judged"], 0);
  EXPECT_EQ(y["without_diagnostics"], 5);
  EXPECT_TRUE(y["links"].empty());
  EXPECT_EQ(fixes["Y"]["flags"].get<std::string>().find("nlos"), std::string::npos);

  expect_judged_fix(json::parse(test::http_get(port, "/api/tags/X").body));

  const json health = json::parse(test::http_get(port, "/api/health").body);
  const json& n = health["counters"]["nlos"];
  EXPECT_EQ(n["judged"], 5);
  EXPECT_EQ(n["nlos"], 1);
  EXPECT_EQ(n["down_weighted"], 1);
  EXPECT_EQ(n["without_diagnostics"], 5);
  EXPECT_EQ(n["fixes_mitigated"], 1);
  ASSERT_EQ(health["pipelines"].size(), 1u);
  EXPECT_EQ(health["pipelines"][0]["nlos"]["kind"], "threshold");
  EXPECT_EQ(health["pipelines"][0]["nlos"]["mitigation"], "weight");
  ASSERT_EQ(health["notices"].size(), 1u) << health["notices"].dump();
  EXPECT_NE(health["notices"][0].get<std::string>().find("pipeline 'blocked-aware': tag Y"),
            std::string::npos);
  const std::string metrics = test::http_get(port, "/metrics").body;
  EXPECT_NE(metrics.find("rtls_nlos_judged_total 5"), std::string::npos);
  EXPECT_NE(metrics.find("rtls_nlos_without_diagnostics_total 5"), std::string::npos);

  // Diagnostics that break the rules are refused by name, and the next line still counts.
  const std::string bad = R"({"t":2,"tag":"X","type":"range","anchor":"A1","range":4,)"
                          R"("diag":[{"anchor":"A1","fp_ampl1":-1}]})"
                          "\n" +
                          encode_json(blocked_epoch("X", 2.0, true), true, a) + "\n";
  const auto rb = test::http_request(port, "POST", "/api/ingest", bad);
  const json jb = json::parse(rb.body);
  EXPECT_EQ(jb["accepted"], 1);
  EXPECT_EQ(jb["rejected"], 1);
  EXPECT_NE(jb["first_error"].get<std::string>().find("field 'diag[0].fp_ampl1'"), std::string::npos)
      << rb.body;
  server.stop();
}

TEST(ServerNlos, FixesOverMqttCarryTheJudgement) {
  RTLS_REQUIRE_MOSQUITTO();
  test::MosquittoBroker broker("server_nlos_mqtt");
  Server server(load_config(write_site("server_nlos_mqtt", "", broker.port())));
  server.start();
  std::mutex m;
  std::vector<json> got;
  MqttOptions o;
  o.port = broker.port();
  MqttClient dashboard(o, [&](std::string_view, std::string_view payload) {
    const json j = json::parse(payload, nullptr, false);
    if (j.is_discarded() || j["type"] != "fix") return;
    std::lock_guard lock(m);
    got.push_back(j);
  });
  dashboard.subscribe("rtls/lab/tags/+/position");
  ASSERT_TRUE(dashboard.wait_connected(5.0));
  MqttClient gateway(o, nullptr);
  ASSERT_TRUE(gateway.wait_connected(5.0));
  std::this_thread::sleep_for(300ms);
  ASSERT_TRUE(gateway.publish(ingest_topic("lab", ingest_shard("M", 1), false),
                              encode_json(blocked_epoch("M", 1.0, true), true, test::lab_box())));
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(50ms);
    std::lock_guard lock(m);
    if (!got.empty()) break;
  }
  std::lock_guard lock(m);
  ASSERT_EQ(got.size(), 1u);
  expect_judged_fix(got[0]);
}

TEST(ServerNlos, APipelineModelThatCannotBeUsedIsAConfigError) {
  const auto site = write_site("server_nlos_bad");
  std::filesystem::remove(site.parent_path() / "threshold.json");
  const ServerConfig parsed = load_config(site);  // parsing reads the path; the server loads it
  EXPECT_NE(parsed.pipelines[0].nlos.model_path.find("threshold.json"), std::string::npos);
  try {
    Server server(parsed);
    FAIL() << "a missing model file must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("pipelines[0].nlos.model ("), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("threshold.json"), std::string::npos) << e.what();
  }
  const auto correct = write_site("server_nlos_correct");
  {
    std::string text;
    {
      std::ifstream in(correct);
      text.assign(std::istreambuf_iterator<char>(in), {});
    }
    text.replace(text.find("mitigation: weight"), 18, "mitigation: correct");
    std::ofstream(correct) << text;
  }
  try {
    (void)load_config(correct);
    FAIL() << "correct without a bias model must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs bias_model"), std::string::npos) << e.what();
  }
  try {
    (void)load_config(write_site("server_nlos_key", ", sigma: 3"));
    FAIL() << "an unknown key must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sigma"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rtls::serve
