// The ring of recent errors and the rate-limited log: exact cases of the limiter, the ring and the
// cleaning of hostile text; and in the real server, rejected ingest over HTTP and UDP shows up in
// /api/health `errors` with its message, and log levels are checked by name.
#include "rtls/serve/error_log.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <thread>

#include "rtls/serve/config.hpp"
#include "rtls/serve/log.hpp"
#include "rtls/serve/server.hpp"
#include "support/http_test_client.hpp"

namespace rtls::serve {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST(ErrorLog, RateLimitsEachKindAndSaysHowManyWereHeldBack) {
  ErrorLog log(10.0);
  EXPECT_EQ(log.note("udp", "bad one", 100.0), "udp: bad one");
  EXPECT_EQ(log.note("udp", "bad two", 101.0), "");
  EXPECT_EQ(log.note("udp", "bad three", 105.0), "");
  EXPECT_EQ(log.note("http", "other kind", 105.0), "http: other kind");  // kinds are limited apart
  EXPECT_EQ(log.note("udp", "bad four", 110.0), "udp: bad four (2 more since the last line of this kind)");
  EXPECT_EQ(log.note("udp", "bad five", 121.0), "udp: bad five");
  const auto kinds = log.snapshot();
  ASSERT_EQ(kinds.size(), 2u);
  EXPECT_EQ(kinds[0].name, "udp");
  EXPECT_EQ(kinds[0].count, 5u);
  ASSERT_EQ(kinds[0].recent.size(), 5u);
  EXPECT_EQ(kinds[0].recent.front().message, "bad one");
  EXPECT_DOUBLE_EQ(kinds[0].recent.back().t, 121.0);
}

TEST(ErrorLog, KeepsTheLastSixteenAndCleansHostileText) {
  ErrorLog log(0.0);
  for (int i = 0; i < 40; ++i) log.note("udp", "error " + std::to_string(i), i);
  auto k = log.snapshot().at(0);
  EXPECT_EQ(k.count, 40u);
  ASSERT_EQ(k.recent.size(), ErrorLog::kRecent);
  EXPECT_EQ(k.recent.front().message, "error 24");
  EXPECT_EQ(k.recent.back().message, "error 39");
  const std::string line = log.note("udp", std::string("a\nb\x1b[31m") + std::string(5000, 'x'), 50.0);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.find('\x1b'), std::string::npos);
  EXPECT_LT(line.size(), ErrorLog::kMaxMessage + 64);
  for (int i = 0; i < 100; ++i) log.note("kind" + std::to_string(i), "x", 60.0);
  EXPECT_EQ(log.snapshot().size(), ErrorLog::kMaxKinds);
}

TEST(ErrorLog, LogLevelsByName) {
  EXPECT_EQ(log_level_from_name("debug"), LogLevel::kDebug);
  EXPECT_EQ(log_level_from_name("warn"), LogLevel::kWarning);
  EXPECT_EQ(log_level_from_name("off"), LogLevel::kOff);
  try {
    log_level_from_name("loud");
    ADD_FAILURE() << "took 'loud'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trace, debug, info, warning, error, off"), std::string::npos)
        << e.what();
  }
  try {
    parse_config("anchors: [{id: A, position: [0, 0, 0]}]\nserver: {log_level: loud}\n", "site.yaml", ".");
    ADD_FAILURE() << "took log_level loud";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("server.log_level"), std::string::npos) << e.what();
  }
  set_log_level(LogLevel::kError);
  EXPECT_EQ(log_level(), LogLevel::kError);
  set_log_level(LogLevel::kInfo);
}

TEST(ServerErrors, RejectedIngestShowsUpInHealthWithItsMessage) {
  ServerConfig c;
  c.site.name = "lab";
  c.site.anchors = AnchorSet({{"A0", {0, 0, 0}}, {"A1", {5, 0, 0}}, {"A2", {0, 5, 0}}, {"A3", {5, 5, 2}}});
  c.listen = "127.0.0.1:0";
  c.udp = "127.0.0.1:0";
  c.pipelines = {default_pipeline()};
  c.live.workers = 1;
  c.log_level = LogLevel::kOff;  // the test reads the ring, not stderr
  Server server(c);
  server.start();
  const unsigned short port = server.http_port();
  test::http_request(port, "POST", "/api/ingest", "{\"tag\": 1}\nnot json\n");
  test::udp_send(server.udp_port(), R"({"tag":"T","t":1,"type":"range","anchor":"NOPE","range":2})");
  json errors;
  for (int i = 0; i < 50; ++i) {
    errors = json::parse(test::http_get(port, "/api/health").body)["errors"];
    if (errors.contains("udp_ingest")) break;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(errors.contains("http_ingest")) << errors.dump();
  EXPECT_EQ(errors["http_ingest"]["count"], 1);  // one request, its latest rejection
  EXPECT_NE(errors["http_ingest"]["recent"][0]["message"].get<std::string>().find("line 2"),
            std::string::npos)
      << errors.dump();
  ASSERT_TRUE(errors.contains("udp_ingest")) << errors.dump();
  EXPECT_NE(errors["udp_ingest"]["recent"][0]["message"].get<std::string>().find("NOPE"), std::string::npos)
      << errors.dump();
  EXPECT_GT(errors["udp_ingest"]["recent"][0]["t"].get<double>(), 1.7e9);
  server.stop();
  set_log_level(LogLevel::kInfo);
}

}  // namespace
}  // namespace rtls::serve
