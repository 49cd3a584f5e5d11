// `rtls serve` against hostile ingest (UDP, JSON lines), end to end: the real binary, real sockets on
// 127.0.0.1, raw bytes where a client library would clean them up. Each test is a regression test of one
// finding of the security review: it failed (a leaked file, a crash, a 500, a frozen tag, a spinning accept
// loop) before the server was hardened.
#include <gtest/gtest.h>

#include "cli/serve_security_support.hpp"

namespace rtls::test {
namespace {

using namespace rtls::test::security;

// ---------------------------------------------------------------------------------------------------
// 3. A binary UDP record whose tag is not UTF-8

TEST(ServeSecurity, UdpRecordWithANonUtf8TagIsRejected) {
  auto server = start(config_file("udp-utf8", site_config("", "ingest: {udp: \"127.0.0.1:0\"}\n")));
  ASSERT_NE(server->port(), 0) << server->output();
  const unsigned short udp = udp_port(*server);
  ASSERT_NE(udp, 0) << server->output();
  UdpSender sender(udp);
  ASSERT_TRUE(sender.send(binary_epoch("T\xff\xfe", 1000.0)));
  const auto h =
      health_when(server->port(), [](const json& j) { return counter(j, "udp", "datagrams") >= 1; });
  ASSERT_TRUE(h) << "GET /api/health did not answer 200 with JSON after the datagram";
  EXPECT_EQ(counter(h, "udp", "datagrams"), 1);
  EXPECT_EQ(counter(h, "udp", "invalid"), 1) << h->dump();
  EXPECT_EQ(counter(h, "udp", "messages"), 0);
  EXPECT_EQ(get(server->port(), "/api/health").status, 200);
  const HttpResult tags = get(server->port(), "/api/tags");
  EXPECT_EQ(tags.status, 200);
  EXPECT_EQ(json::parse(tags.body, nullptr, false), json::array()) << tags.body;
  // a good record of a good tag still goes through afterwards
  ASSERT_TRUE(sender.send(binary_epoch("T1", 1000.0)));
  EXPECT_TRUE(wait_until([&] { return get(server->port(), "/api/tags/T1").status == 200; }, 5000ms));
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 7. and 8. Times: absurd, repeated, backwards

/// Waits until the latest fix of `tag` has time `t`; the fix's t (NaN if none).
double wait_fix_time(unsigned short port, const std::string& tag, double t) {
  double got = std::nan("");
  wait_until(
      [&] {
        const auto j = get_json(port, "/api/tags/" + tag);
        if (j && j->contains("t") && (*j)["t"].is_number()) got = (*j)["t"].get<double>();
        return got == t;
      },
      5000ms);
  return got;
}

// Both kinds of stream: whole epochs (solved at once) and single measurements (epoch assembly, where
// before the fix one part at 1e308 made every later part "late" for ever).
TEST(ServeSecurity, OneAbsurdTimeDoesNotStopATag) {
  auto server = start(config_file("time-absurd", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  std::string body;
  for (int i = 0; i < 5; ++i) body += epoch_line("T1", 1000.0 + 0.25 * i) + "\n";
  for (int i = 0; i < 3; ++i) body += part_lines("S1", num(1000.0 + 0.25 * i));
  ASSERT_EQ(post_lines(port, body).status, 200);
  ASSERT_EQ(wait_fix_time(port, "T1", 1001.0), 1001.0);
  ASSERT_EQ(wait_fix_time(port, "S1", 1000.5), 1000.5);
  ASSERT_EQ(post_lines(port, epoch_line("T1", "1e308")).status, 200);
  ASSERT_EQ(post_lines(port, part_lines("S1", "1e308", 1)).status, 200);
  body.clear();
  for (int i = 5; i < 10; ++i) body += epoch_line("T1", 1000.0 + 0.25 * i) + "\n";
  for (int i = 3; i < 7; ++i) body += part_lines("S1", num(1000.0 + 0.25 * i));
  ASSERT_EQ(post_lines(port, body).status, 200);
  EXPECT_EQ(wait_fix_time(port, "T1", 1002.25), 1002.25)
      << "the tag of whole epochs stopped after the one at t = 1e308";
  EXPECT_EQ(wait_fix_time(port, "S1", 1001.5), 1001.5)
      << "the tag of single measurements stopped after the one at t = 1e308";
  const auto h = health_when(port, [](const json& j) { return counter(j, "engine", "fixes") >= 17; });
  EXPECT_EQ(counter(h, "engine", "fixes"), 17) << "10 of T1 and 7 of S1, none at t = 1e308";
  EXPECT_EQ(counter(h, "engine", "implausible_time"), 2);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, StreamStartingAtAnAbsurdTimeReanchorsAfterThreeMessages) {
  auto server = start(config_file("time-start", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  ASSERT_EQ(post_lines(port, epoch_line("T2", "1e308")).status, 200);
  ASSERT_EQ(post_lines(port, part_lines("S2", "1e308", 1)).status, 200);
  for (int i = 0; i < 5; ++i) ASSERT_EQ(post_lines(port, epoch_line("T2", 2000.0 + 0.25 * i)).status, 200);
  // single measurements: the rounds at 2000 and 2000.25 are held, the first part at 2000.5 re-anchors
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(post_lines(port, part_lines("S2", num(2000.0 + 0.25 * i))).status, 200);
  EXPECT_EQ(wait_fix_time(port, "T2", 2001.0), 2001.0)
      << "no fix at a normal time after a start at t = 1e308 (whole epochs)";
  EXPECT_EQ(wait_fix_time(port, "S2", 2000.75), 2000.75)
      << "no fix at a normal time after a start at t = 1e308 (single measurements)";
  const auto h =
      health_when(port, [](const json& j) { return counter(j, "engine", "time_reanchored") >= 2; });
  EXPECT_EQ(counter(h, "engine", "time_reanchored"), 2);
  // T2: the epochs at 2000 and 2000.25 are held (2); S2: the 10 parts of those two rounds (only a newer
  // time confirms a new timeline, so parts of one round count once as a vote).
  EXPECT_GE(counter(h, "engine", "implausible_time"), 4);
  EXPECT_EQ(get(port, "/api/health").status, 200);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

// The first message of a tag is taken at face value, so a new (spoofed) tag that starts at t = 1e308
// gets one fix there. That must not move the whole site's clock: every other tag would be "lost".
TEST(ServeSecurity, AnAbsurdFirstTimeOfANewTagDoesNotMakeOtherTagsLost) {
  auto server = start(config_file("time-site", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  ASSERT_EQ(post_lines(port, epoch_line("T3", 2000.0)).status, 200);
  ASSERT_EQ(wait_fix_time(port, "T3", 2000.0), 2000.0);
  ASSERT_EQ(post_lines(port, epoch_line("T2", "1e308")).status, 200);
  for (int i = 0; i < 3; ++i) ASSERT_EQ(post_lines(port, epoch_line("T2", 2000.25 + 0.25 * i)).status, 200);
  ASSERT_EQ(wait_fix_time(port, "T2", 2000.75), 2000.75);
  std::this_thread::sleep_for(1000ms);  // alerts are evaluated every 250 ms
  const HttpResult alerts = get(port, "/api/alerts");
  ASSERT_EQ(alerts.status, 200);
  const json a = json::parse(alerts.body, nullptr, false);
  ASSERT_TRUE(a.is_array()) << alerts.body.substr(0, 300);
  for (const json& alert : a)
    EXPECT_NE(alert.value("id", ""), "T3")
        << "T3 reported 0.75 s (site time) ago: " << alert.dump().substr(0, 300);
  const auto h = get_json(port, "/api/health");
  ASSERT_TRUE(h);
  EXPECT_LT((*h)["site_time"].get<double>(), 1e12) << "the site clock follows one absurd time";
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, RepeatedAndOlderCompleteEpochsAreDroppedAndCounted) {
  auto server = start(config_file("time-dup", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  ASSERT_EQ(post_lines(port, epoch_line("T1", 1000.0)).status, 200);
  ASSERT_EQ(post_lines(port, epoch_line("T1", 1000.0)).status, 200);
  ASSERT_EQ(post_lines(port, epoch_line("T1", 999.5)).status, 200);
  const auto h = health_when(port, [](const json& j) {
    return counter(j, "engine", "fixes") + counter(j, "engine", "duplicate_epochs") +
               counter(j, "engine", "backwards") >=
           3;
  });
  EXPECT_EQ(counter(h, "engine", "duplicate_epochs"), 1);
  EXPECT_EQ(counter(h, "engine", "backwards"), 1);
  EXPECT_EQ(counter(h, "engine", "fixes"), 1);
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 12. Tag limit and eviction

TEST(ServeSecurity, NewTagsBeyondMaxTagsAreRefused) {
  auto server =
      start(config_file("max-tags", site_config("", "ingest: {udp: \"127.0.0.1:0\", max_tags: 50}\n")));
  ASSERT_NE(server->port(), 0) << server->output();
  const unsigned short udp = udp_port(*server);
  ASSERT_NE(udp, 0) << server->output();
  UdpSender sender(udp);
  for (int d = 0; d < 50; ++d) {
    std::string datagram;
    for (int k = 0; k < 10; ++k) datagram += epoch_line("spoof" + std::to_string(d * 10 + k), 1000.0) + "\n";
    ASSERT_TRUE(sender.send(datagram));
    if (d % 10 == 9) std::this_thread::sleep_for(5ms);  // well inside the default 4 MiB buffer anyway
  }
  const auto h = health_when(server->port(), [](const json& j) {
    return counter(j, "udp", "messages") == 500 &&
           counter(j, "engine", "submitted") + counter(j, "engine", "tag_limit") == 500 &&
           counter(j, "engine", "fixes") == counter(j, "engine", "submitted");
  });
  EXPECT_EQ(counter(h, "udp", "messages"), 500);
  EXPECT_EQ(counter(h, "udp", "kernel_drops"), 0);
  EXPECT_GT(counter(h, "engine", "tag_limit"), 0);
  EXPECT_EQ(counter(h, "engine", "tag_limit"), 450);
  const HttpResult tags = get(server->port(), "/api/tags");
  ASSERT_EQ(tags.status, 200);
  const json t = json::parse(tags.body, nullptr, false);
  ASSERT_TRUE(t.is_array());
  EXPECT_LE(t.size(), 50u);
  EXPECT_EQ(t.size(), 50u);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, IdleTagsAreEvictedAfterTagTimeout) {
  auto server = start(config_file("evict", site_config("", "ingest: {tag_timeout: 1}\n")));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  std::string body;
  for (int k = 0; k < 5; ++k) body += epoch_line("idle" + std::to_string(k), 1000.0) + "\n";
  ASSERT_EQ(post_lines(port, body).status, 200);
  const auto sent = Clock::now();
  size_t seen = 0;
  wait_until(
      [&] {
        const auto t = get_json(port, "/api/tags");
        seen = t ? t->size() : 0;
        return seen == 5;
      },
      3000ms);
  ASSERT_EQ(seen, 5u);
  size_t left = 5;
  const bool gone = wait_until(
      [&] {
        const auto t = get_json(port, "/api/tags");
        left = t ? t->size() : 99;
        return left == 0;
      },
      std::chrono::duration_cast<std::chrono::milliseconds>(sent + 3s - Clock::now()));
  EXPECT_TRUE(gone) << left << " tags still in /api/tags 3 s after their only message (tag_timeout 1 s)";
  const auto h = get_json(port, "/api/health");
  EXPECT_GE(counter(h, "engine", "evicted"), 5);
  EXPECT_TRUE(h && (*h)["tags"].empty()) << (h ? (*h)["tags"].dump() : "");
  EXPECT_EQ(server->terminate(), 0);
}

// Tags restored from the history at start-up are held like any other: forgotten after tag_timeout.
// ---------------------------------------------------------------------------------------------------
// 13. Kernel drops of UDP datagrams are counted

TEST(ServeSecurity, KernelUdpDropsAreVisible) {
  auto server =
      start(config_file("kernel-drops", site_config("",
                                                    "ingest: {udp: \"127.0.0.1:0\", udp_receive_buffer: "
                                                    "4096, workers: 1}\n")));
  ASSERT_NE(server->port(), 0) << server->output();
  const unsigned short udp = udp_port(*server);
  ASSERT_NE(udp, 0) << server->output();
  UdpSender sender(udp);
  int64_t sent = 0;
  const auto burst_until = Clock::now() + 5s;
  for (int i = 0; i < 20000 && Clock::now() < burst_until; ++i) {
    const std::string line = "{\"t\":" + num(1000.0 + 0.01 * i) +
                             ",\"tag\":\"K\",\"type\":\"range\",\"anchor\":\"A0\",\"range\":4.2}";
    if (sender.send(line)) ++sent;
  }
  ASSERT_GT(sent, 10000);
  // Until the server has read everything that reached its socket.
  int64_t last = -2;
  std::optional<json> h;
  wait_until(
      [&] {
        std::this_thread::sleep_for(200ms);
        h = get_json(server->port(), "/api/health");
        const int64_t now = counter(h, "udp", "datagrams");
        const bool stable = now == last;
        last = now;
        return stable;
      },
      5000ms);
  const int64_t datagrams_before = counter(h, "udp", "datagrams"),
                drops_before = counter(h, "udp", "kernel_drops");
  std::cout << "[          ] " << sent << " sent, " << datagrams_before << " received, " << drops_before
            << " kernel drops (granted buffer " << counter(h, "udp", "receive_buffer") << " bytes)\n";
  EXPECT_GT(drops_before, 0) << "a burst of " << sent
                             << " datagrams into a 4 KiB buffer and no drop reported";
  EXPECT_EQ(datagrams_before + drops_before, sent)
      << "every datagram sent is either received or a counted drop";
  // One more datagram after the burst: counted as received, and no drop appears out of nowhere.
  ASSERT_TRUE(sender.send(
      std::string("{\"t\":2000,\"tag\":\"K\",\"type\":\"range\",\"anchor\":\"A0\",\"range\":4.2}")));
  ++sent;
  h = health_when(
      server->port(), [&](const json& j) { return counter(j, "udp", "datagrams") == datagrams_before + 1; },
      3000ms);
  EXPECT_EQ(counter(h, "udp", "datagrams"), datagrams_before + 1);
  EXPECT_EQ(counter(h, "udp", "kernel_drops"), drops_before);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 15. The first error stays, the last one follows

TEST(ServeSecurity, IngestKeepsTheFirstErrorAndUpdatesTheLast) {
  auto server = start(config_file("errors", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  const HttpResult a =
      post_lines(port, R"({"t": 1, "tag": "T1", "type": "range", "anchor": "NOPE", "range": 1})");
  EXPECT_EQ(a.status, 400) << a.body;
  const HttpResult b =
      post_lines(port, R"({"t": 1, "tag": "T1", "type": "range", "anchor": "A0", "range": "far"})");
  EXPECT_EQ(b.status, 400) << b.body;
  const auto h = get_json(port, "/api/health");
  const std::string first = counter_text(h, "http_ingest", "first_error");
  const std::string last = counter_text(h, "http_ingest", "last_error");
  EXPECT_NE(first.find("NOPE"), std::string::npos) << first;
  EXPECT_NE(last.find("range"), std::string::npos) << last;
  EXPECT_NE(last.find("expected a number"), std::string::npos) << last;
  EXPECT_EQ(last.find("NOPE"), std::string::npos) << last;
  EXPECT_EQ(counter(h, "http_ingest", "unknown_anchor"), 1);
  EXPECT_EQ(counter(h, "http_ingest", "malformed"), 1);
  EXPECT_EQ(server->terminate(), 0);
}

}  // namespace
}  // namespace rtls::test
