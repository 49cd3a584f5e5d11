// `rtls serve` as users run it: the README's demo command over WebSocket and REST, and a kill -9 in
// the middle of a run that must not lose committed history.
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_support.hpp"
#include "support/http_test_client.hpp"
#include "support/serve_process.hpp"

namespace rtls::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST(ServeCli, DemoGivesLiveFixesOfEveryFirefighterWithFloors) {
  const auto dir = scratch_dir("serve-demo");
  ServeProcess server(
      {"--demo", "--listen", "127.0.0.1:0", "--speed", "5", "--history", (dir / "h.db").string()});
  ASSERT_NE(server.port(), 0) << server.output();
  EXPECT_NE(server.output().find("site 'fire-rescue' (8 anchors, 10 floors)"), std::string::npos)
      << server.output();
  WsClient ws(server.port());
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(R"({"subscribe": "*"})"));
  std::map<std::string, int> floors_seen;
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (floors_seen.size() < 6 && std::chrono::steady_clock::now() < until) {
    const auto m = ws.read(2000ms);
    ASSERT_TRUE(m);
    const json j = json::parse(*m);
    if (j["type"] == "fix" && j["floor"].is_number_integer()) floors_seen[j["id"]] = j["floor"];
  }
  EXPECT_EQ(floors_seen.size(), 6u);
  const json tags = json::parse(http_get(server.port(), "/api/tags").body);
  EXPECT_EQ(tags.size(), 6u);
  for (const json& t : tags) EXPECT_TRUE(t["floor"].is_number_integer()) << t.dump();
  EXPECT_EQ(server.terminate(), 0);
}

TEST(ServeCli, KillingTheServerLosesNoCommittedHistory) {
  const auto dir = scratch_dir("serve-kill");
  const std::string db = (dir / "history.db").string();
  uint64_t committed = 0;
  {
    ServeProcess server({"--demo", "--listen", "127.0.0.1:0", "--speed", "10", "--history", db});
    ASSERT_NE(server.port(), 0) << server.output();
    for (int i = 0; i < 100 && committed < 300; ++i) {
      std::this_thread::sleep_for(100ms);
      const auto h = http_get(server.port(), "/api/health");
      if (h.status == 200) committed = json::parse(h.body)["counters"]["history"]["committed"];
    }
    ASSERT_GE(committed, 300u);
    server.kill_now();  // SIGKILL in the middle of the run
  }
  ServeProcess again({"--demo", "--listen", "127.0.0.1:0", "--speed", "10", "--history", db});
  ASSERT_NE(again.port(), 0) << again.output();
  const auto h = http_get(again.port(), "/api/history?limit=100000");
  ASSERT_EQ(h.status, 200);
  const json rows = json::parse(h.body);
  EXPECT_GE(rows.size(), committed) << "every fix committed before the kill is still there";
  std::map<std::string, int> per_tag;
  for (const json& r : rows) ++per_tag[r["id"]];
  EXPECT_EQ(per_tag.size(), 6u);
  EXPECT_EQ(json::parse(http_get(again.port(), "/api/tags").body).size(), 6u);
  EXPECT_EQ(again.terminate(), 0);
}

TEST(ServeCli, BadArgumentsAndConfigsAreExplained) {
  auto r = run_rtls("serve", "serve-none");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--config FILE, --demo or --replay"), std::string::npos) << r.err;
  const auto bad = write_file("bad-serve.yaml", "anchors: [{id: a, position: [0, 0]}]\n");
  r = run_rtls("serve --config " + bad.string(), "serve-bad");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("anchors[0].position"), std::string::npos) << r.err;
  r = run_rtls("serve --demo --mqtt 127.0.0.1:abc", "serve-mqtt");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--mqtt '127.0.0.1:abc'"), std::string::npos) << r.err;
  r = run_rtls("serve --demo --listen 127.0.0.1:99999", "serve-port");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad port"), std::string::npos) << r.err;
}

TEST(ServeCli, ReplaysARecordingAndExitsWhenDone) {
  const auto data = shared_data() / "bielefeld-twr" / "lab";
  if (!std::filesystem::exists(data / "m2r.ranges.csv")) GTEST_SKIP() << "no shared data";
  const auto dir = scratch_dir("serve-replay");
  const auto cfg =
      write_file("replay.yaml", "anchors_file: " + (data / "anchors_vicon_fit.csv").string() +
                                    "\npipelines: [{solver: gn, filter: none, dims: 2, height: 0.57}]\n" +
                                    "history: {path: " + (dir / "r.db").string() + "}\n");
  const auto r = run_rtls("serve --config " + cfg.string() + " --listen 127.0.0.1:0 --replay " +
                              (data / "m2r.ranges.csv").string() + " --speed 0 --exit-when-done",
                          "serve-replay");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // The run ends with what it did: fixes published, and why the other epochs were not solved.
  const auto at = r.out.find("rtls serve: stopped: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string line = r.out.substr(at, r.out.find('\n', at) - at);
  EXPECT_NE(line.find(" fixes published from "), std::string::npos) << line;
  EXPECT_NE(line.find(" solver failures"), std::string::npos) << line;
  EXPECT_NE(line.find(" input messages rejected"), std::string::npos) << line;
  EXPECT_EQ(line.find("rtls serve: stopped: 0 fixes"), std::string::npos) << line;
  EXPECT_EQ(line.find("from 0 epochs"), std::string::npos)
      << "the engine's counts survive its stop: " << line;
}

}  // namespace
}  // namespace rtls::test
