// `rtls serve` against hostile HTTP and WebSocket clients, end to end: the real binary, real sockets on
// 127.0.0.1, raw bytes where a client library would clean them up. Each test is a regression test of one
// finding of the security review: it failed (a leaked file, a crash, a 500, a frozen tag, a spinning accept
// loop) before the server was hardened.
#include <gtest/gtest.h>

#include "cli/serve_security_support.hpp"

namespace rtls::test {
namespace {

using namespace rtls::test::security;

// ---------------------------------------------------------------------------------------------------
// 1. Static files: only regular files inside the web root

void expect_refused(const RawResponse& r, const std::string& target, size_t received) {
  SCOPED_TRACE("GET " + target);
  EXPECT_TRUE(r.complete) << "no complete answer (" << received << " bytes received)";
  EXPECT_TRUE(r.status == 400 || r.status == 404) << "status " << r.status;
  EXPECT_LT(r.body.size(), 256u) << r.body.substr(0, 200);
  EXPECT_FALSE(json::parse(r.body, nullptr, false).is_discarded()) << r.body.substr(0, 200);
  EXPECT_EQ(r.body.find("root:"), std::string::npos);
  EXPECT_LT(received, 4096u) << "the answer is far larger than an error";
}

TEST(ServeSecurity, StaticPathsNeverLeaveTheWebRoot) {
  auto server = start(config_file("static", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const std::string hostname = slurp("/etc/hostname");
  // //dev/zero last: a server that reads it grows without bound, so it is killed at once if it does not
  // answer (the unfixed server took 23 GB in minutes before the OOM killer stopped it).
  for (const std::string target : {"//etc/hostname", "//proc/self/cmdline", "/%2e%2e/%2e%2e/etc/passwd",
                                   "/..%2f..%2fetc%2fpasswd", "/%2fetc%2fpasswd", "/\\..\\..\\etc\\passwd",
                                   "/../../etc/passwd", "/%2e%2e%2f%2e%2e%2fetc%2fhostname", "//dev/zero"}) {
    size_t received = 0;
    const RawResponse r = raw_get(server->port(), target, &received, 2000ms);
    if (!r.complete) {
      server->kill_now();
      FAIL() << "GET " << target << ": no answer in 2 s (" << received << " bytes); server killed";
    }
    expect_refused(r, target, received);
    if (hostname.size() > 1) {
      EXPECT_EQ(r.body.find(hostname), std::string::npos) << target << " sent /etc/hostname";
    }
    ASSERT_TRUE(server->alive()) << "the server died on GET " << target << "\n" << server->output();
  }
  const RawResponse index = raw_get(server->port(), "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(get(server->port(), "/api/health").status, 200);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, CustomWebRootServesItsIndexButNoSymlinkOutOfIt) {
  const auto dir = scratch_dir("serve-security-webroot");
  const auto root = dir / "root";
  std::filesystem::create_directories(root);
  const std::string page = "<!doctype html><title>custom index</title>\n";
  std::ofstream(root / "index.html") << page;
  std::ofstream(dir / "secret.txt") << "outside the web root\n";
  std::filesystem::create_symlink("/etc/hostname", root / "leak");
  std::filesystem::create_directory_symlink("..", root / "up");
  auto server = start(config_file("webroot", site_config(", web_root: \"" + root.string() + "\"")));
  ASSERT_NE(server->port(), 0) << server->output();
  for (const std::string target : {"/leak", "/up/secret.txt", "/up", "/up/root/../secret.txt"}) {
    size_t received = 0;
    const RawResponse r = raw_get(server->port(), target, &received);
    expect_refused(r, target, received);
    EXPECT_EQ(r.status, 404) << target;
    EXPECT_EQ(r.body.find("outside"), std::string::npos) << target;
    ASSERT_TRUE(server->alive()) << target;
  }
  const RawResponse index = raw_get(server->port(), "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, page);
  EXPECT_EQ(get(server->port(), "/api/health").status, 200);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 2. A raw 0xFF in a REST path

TEST(ServeSecurity, InvalidUtf8InARestPathGetsAJson404) {
  auto server = start(config_file("utf8-path", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  for (const std::string target : {"/api/tags/\xff", "/api/tags/%ff%fe", "/api/\xff\xfe"}) {
    SCOPED_TRACE(target);
    const RawResponse r = raw_get(server->port(), target);
    ASSERT_TRUE(r.complete);
    EXPECT_EQ(r.status, 404);
    EXPECT_FALSE(json::parse(r.body, nullptr, false).is_discarded()) << r.body;
    ASSERT_TRUE(server->alive()) << server->output();
  }
  EXPECT_EQ(get(server->port(), "/api/health").status, 200);
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 6. HEAD on a keep-alive connection

TEST(ServeSecurity, HeadOnAKeepAliveConnectionSendsNoBody) {
  auto server = start(config_file("head", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const HttpResult page = get(server->port(), "/");
  ASSERT_EQ(page.status, 200);
  ASSERT_FALSE(page.body.empty());

  RawConn c(server->port());
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(c.send("HEAD / HTTP/1.1\r\nHost: x\r\n\r\n"));
  c.read_until([](const std::string& d) { return parse_response(d, 0, true).complete; }, 3000ms);
  const RawResponse head = parse_response(c.data(), 0, true);
  ASSERT_TRUE(head.complete) << c.data();
  EXPECT_EQ(head.status, 200);
  ASSERT_TRUE(head.headers.count("content-length")) << c.data();
  EXPECT_EQ(head.headers.at("content-length"), std::to_string(page.body.size()));
  // Give a wrongly sent body the time to arrive, then ask for the next resource on the same socket.
  c.read_until([](const std::string&) { return false; }, 300ms);
  EXPECT_EQ(c.data().size(), head.end) << "bytes after the HEAD response: " << c.data().substr(head.end, 80);
  ASSERT_FALSE(c.peer_closed()) << "the server closed the keep-alive connection after HEAD";
  ASSERT_TRUE(c.send("GET /api/health HTTP/1.1\r\nHost: x\r\n\r\n"));
  c.read_until([&](const std::string& d) { return parse_response(d, head.end).complete; }, 3000ms);
  const RawResponse next = parse_response(c.data(), head.end);
  ASSERT_TRUE(next.complete) << "the second response does not parse as HTTP: "
                             << c.data().substr(head.end, 120);
  EXPECT_EQ(next.status, 200);
  EXPECT_FALSE(json::parse(next.body, nullptr, false).is_discarded()) << next.body.substr(0, 200);
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 9. and 10. Tokens

TEST(ServeSecurity, ListeningBeyondLoopbackNeedsAToken) {
  const std::string cfg = config_file("listen-any", site_config());
  ServeProcessOptions o;
  o.capture_stderr = true;
  o.env = {"RTLS_TOKEN="};  // empty: no token from the environment
  {
    // A server that (wrongly) started is killed by the destructor instead of hanging the test.
    auto refused = start(cfg, {"--listen", "0.0.0.0:0"}, o);
    EXPECT_EQ(refused->port(), 0) << "started on 0.0.0.0 without a token\n" << refused->output();
    EXPECT_EQ(refused->terminate(), 2) << refused->output();
    EXPECT_NE(refused->output().find("server.listen"), std::string::npos) << refused->output();
    EXPECT_NE(refused->output().find("token"), std::string::npos) << refused->output();
  }
  const auto token_file = write_file("serve-security-token.txt", "s3cret-from-a-file\n");
  auto server = start(cfg, {"--listen", "0.0.0.0:0", "--token-file", token_file.string()}, o);
  ASSERT_NE(server->port(), 0) << server->output();
  EXPECT_EQ(get(server->port(), "/api/health").status, 401);
  EXPECT_EQ(
      http(server->port(), "GET", "/api/health", "", {{"Authorization", "Bearer s3cret-from-a-file"}}).status,
      200);
  EXPECT_EQ(server->output().find("--token is visible"), std::string::npos) << server->output();
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, TokenFromTheEnvironmentAndTheWarningOnlyForDashDashToken) {
  const std::string cfg = config_file("token-env", site_config());
  ServeProcessOptions o;
  o.capture_stderr = true;
  o.env = {"RTLS_TOKEN=abc"};
  {
    auto server = start(cfg, {}, o);
    ASSERT_NE(server->port(), 0) << server->output();
    EXPECT_EQ(get(server->port(), "/api/tags").status, 401);
    EXPECT_EQ(http(server->port(), "GET", "/api/tags", "", {{"Authorization", "Bearer abc"}}).status, 200);
    EXPECT_EQ(http(server->port(), "GET", "/api/tags", "", {{"Authorization", "Bearer abd"}}).status, 401);
    EXPECT_EQ(server->output().find("--token is visible"), std::string::npos) << server->output();
    EXPECT_EQ(server->terminate(), 0);
  }
  {
    o.env.clear();
    auto server = start(cfg, {"--token", "xyz"}, o);
    ASSERT_NE(server->port(), 0) << server->output();
    EXPECT_NE(server->output().find("--token is visible"), std::string::npos) << server->output();
    EXPECT_EQ(get(server->port(), "/api/tags").status, 401);
    EXPECT_EQ(http(server->port(), "GET", "/api/tags", "", {{"Authorization", "Bearer xyz"}}).status, 200);
    EXPECT_EQ(server->terminate(), 0);
  }
}

TEST(ServeSecurity, WithATokenEveryApiCallNeedsItButTheViewDoesNot) {
  auto server = start(config_file("token-all", site_config(", token: t0k3n")));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  const Headers auth{{"Authorization", "Bearer t0k3n"}};
  ASSERT_EQ(post_lines(port, epoch_line("T1", 1000.0), auth).status, 200);
  for (const std::string target :
       {"/api/site", "/api/anchors", "/api/tags", "/api/tags/T1", "/api/tags/nobody", "/api/history",
        "/api/alerts", "/api/health", "/metrics"}) {
    SCOPED_TRACE(target);
    const HttpResult without = get(port, target);
    EXPECT_EQ(without.status, 401);
    EXPECT_EQ(without.body.find("\"x\""), std::string::npos) << without.body.substr(0, 200);
    EXPECT_NE(http(port, "GET", target, "", auth).status, 401);
    EXPECT_EQ(get(port, target + "?token=t0k3n").status, 401);  // a token in the URL is ignored
    EXPECT_EQ(http(port, "GET", target, "", {{"Authorization", "Bearer t0k3m"}}).status, 401);
  }
  EXPECT_EQ(post_lines(port, epoch_line("T1", 1001.0)).status, 401);
  // An unknown /api/ path is under /api/* too: without the token it should not say which paths exist.
  EXPECT_EQ(get(port, "/api/nothing").status, 401) << "unknown /api/ path without the token";
  EXPECT_EQ(http(port, "GET", "/api/nothing", "", auth).status, 404);
  for (const std::string target : {"/", "/index.html", "/app.js", "/style.css"}) {
    EXPECT_EQ(get(port, target).status, 200) << target;
  }
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 11. WebSocket subscription limit

std::string subscribe_message(int first, int count) {
  std::string m = "{\"subscribe\": [";
  for (int i = 0; i < count; ++i) m += (i ? ",\"t" : "\"t") + std::to_string(first + i) + "\"";
  return m + "]}";
}

/// The next error message on `ws` (nothing if another kind or none arrives).
std::optional<std::string> error_reply(WsClient& ws) {
  const auto m = ws.read(3000ms);
  if (!m) return std::nullopt;
  const json j = json::parse(*m, nullptr, false);
  if (j.is_discarded() || j.value("type", "") != "error") return std::nullopt;
  return j.value("message", "");
}

TEST(ServeSecurity, WebSocketSubscriptionsAreLimitedPerConnection) {
  auto server = start(config_file("ws-limit", site_config()));
  ASSERT_NE(server->port(), 0) << server->output();
  const auto port = server->port();
  {  // one message above the limit
    WsClient ws(port);
    ASSERT_TRUE(ws.connected());
    ASSERT_TRUE(ws.send(subscribe_message(0, 1001)));
    const auto e = error_reply(ws);
    ASSERT_TRUE(e) << "no error reply to 1001 tag ids in one message";
    EXPECT_NE(e->find("1000"), std::string::npos) << *e;
    const auto h = get_json(port, "/api/health");
    EXPECT_EQ(counter(h, "http", "ws_subscription_limit"), 1)
        << "the refusal of one long list is not counted";
  }
  WsClient ws(port);
  ASSERT_TRUE(ws.connected());
  ASSERT_TRUE(ws.send(subscribe_message(0, 600)));    // accepted: no reply
  ASSERT_TRUE(ws.send(subscribe_message(0, 600)));    // the same ids again: still 600
  ASSERT_TRUE(ws.send(subscribe_message(600, 500)));  // 1100 in all: refused
  const auto e = error_reply(ws);
  ASSERT_TRUE(e) << "no error reply to 1100 tag ids over three messages";
  EXPECT_NE(e->find("1000"), std::string::npos) << *e;
  const auto h = get_json(port, "/api/health");
  EXPECT_EQ(counter(h, "http", "ws_subscription_limit"), 2);
  // the connection is still usable, and "*" still works
  ASSERT_TRUE(ws.send(R"({"subscribe": "*"})"));
  ASSERT_EQ(post_lines(port, epoch_line("T1", 1000.0)).status, 200);
  bool fix = false;
  for (int i = 0; i < 10 && !fix && ws.connected(); ++i) {
    const auto m = ws.read(3000ms);
    if (!m) break;
    const json j = json::parse(*m, nullptr, false);
    fix = !j.is_discarded() && j.value("type", "") == "fix" && j.value("id", "") == "T1";
  }
  EXPECT_TRUE(fix) << "no fix over the \"*\" subscription after the refusals";
  EXPECT_EQ(server->terminate(), 0);
}

// ---------------------------------------------------------------------------------------------------
// 14. Out of descriptors: count and back off, do not spin

TEST(ServeSecurity, OutOfDescriptorsTheAcceptLoopBacksOff) {
  ServeProcessOptions o;
  o.prefix = {"prlimit", "--nofile=64:64"};
  auto server = start(config_file("nofile", site_config("", "ingest: {workers: 1}\n")), {}, o);
  ASSERT_NE(server->port(), 0) << server->output();
  ASSERT_GT(server->pid(), 0);
  const std::string limits = slurp("/proc/" + std::to_string(server->pid()) + "/limits");
  const size_t at = limits.find("Max open files");
  ASSERT_NE(at, std::string::npos) << limits;
  const std::string line = limits.substr(at, limits.find('\n', at) - at);
  ASSERT_EQ(std::atoi(line.c_str() + line.find_first_of("0123456789")), 64) << line;
  ASSERT_EQ(get(server->port(), "/api/health").status, 200);
  {
    std::vector<std::unique_ptr<RawConn>> conns;
    for (int i = 0; i < 100; ++i) {
      conns.push_back(std::make_unique<RawConn>(server->port()));
      ASSERT_TRUE(conns.back()->ok()) << "connection " << i;
    }
    std::this_thread::sleep_for(300ms);  // the server accepts until it runs out
    const double cpu0 = cpu_seconds(server->pid());
    const auto t0 = Clock::now();
    std::this_thread::sleep_for(1s);
    const double cpu1 = cpu_seconds(server->pid());
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    ASSERT_GE(cpu0, 0.0);
    std::cout << "[          ] server CPU " << cpu1 - cpu0 << " s in " << wall
              << " s with 100 connections open\n";
    EXPECT_LT(cpu1 - cpu0, 0.5) << "the accept loop spins while out of descriptors";
    ASSERT_TRUE(server->alive()) << server->output();
  }  // all closed
  int status = 0;
  std::optional<json> h;
  wait_until(
      [&] {
        h = get_json(server->port(), "/api/health", &status);
        return status == 200;
      },
      5000ms);
  EXPECT_EQ(status, 200) << "no health after the connections closed";
  EXPECT_GT(counter(h, "http", "accept_errors"), 0);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

}  // namespace
}  // namespace rtls::test
