// `rtls serve` against hostile input, end to end: the real binary, real sockets on 127.0.0.1, raw bytes
// where a client library would clean them up. Each test is a regression test of one finding of the
// security review: it failed (a leaked file, a crash, a 500, a frozen tag, a spinning accept loop)
// before the server was hardened.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "cli_support.hpp"
#include "serve/http_test_client.hpp"
#include "support/serve_process.hpp"

namespace rtls::test {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------------
// The site, configs and measurements

struct AnchorPos {
  const char* id;
  double x, y, z;
};
constexpr std::array<AnchorPos, 5> kAnchors{
    {{"A0", 0, 0, 0.5}, {"A1", 10, 0, 2.5}, {"A2", 10, 10, 0.5}, {"A3", 0, 10, 2.5}, {"A4", 5, 5, 4.0}}};

/// The lab site; `server_extra` goes into the server map (", token: x"), `rest` after everything.
std::string site_config(const std::string& server_extra = "", const std::string& rest = "") {
  std::string c = "site: {name: lab}\nanchors:\n";
  for (const auto& a : kAnchors) {
    char line[128];
    std::snprintf(line, sizeof line, "  - {id: %s, position: [%g, %g, %g]}\n", a.id, a.x, a.y, a.z);
    c += line;
  }
  c += "server: {listen: \"127.0.0.1:0\"" + server_extra + "}\n";
  c += "pipelines: [{solver: gn, filter: none}]\n";
  return c + rest;
}

std::string config_file(const std::string& name, const std::string& text) {
  return write_file("serve-security-" + name + ".yaml", text).string();
}

/// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

double range_to(const AnchorPos& a, double x, double y, double z) {
  return std::sqrt((x - a.x) * (x - a.x) + (y - a.y) * (y - a.y) + (z - a.z) * (z - a.z));
}

/// One complete epoch (exact ranges to all five anchors) as a JSON line; t as text ("1e308").
std::string epoch_line(const std::string& tag, const std::string& t, double x = 4.0, double y = 3.0,
                       double z = 1.2) {
  std::string s = "{\"t\": " + t + ", \"tag\": \"" + tag + "\", \"ranges\": [";
  for (size_t i = 0; i < kAnchors.size(); ++i) {
    if (i) s += ", ";
    s += std::string("{\"anchor\": \"") + kAnchors[i].id +
         "\", \"range\": " + num(range_to(kAnchors[i], x, y, z)) + "}";
  }
  return s + "]}";
}
std::string epoch_line(const std::string& tag, double t) { return epoch_line(tag, num(t)); }

/// The same epoch as single range measurements, one JSON line each (they go through epoch assembly);
/// the first `count` anchors.
std::string part_lines(const std::string& tag, const std::string& t, size_t count = kAnchors.size()) {
  std::string s;
  for (size_t i = 0; i < count; ++i)
    s += "{\"t\": " + t + ", \"tag\": \"" + tag + "\", \"type\": \"range\", \"anchor\": \"" + kAnchors[i].id +
         "\", \"range\": " + num(range_to(kAnchors[i], 4.0, 3.0, 1.2)) + "}\n";
  return s;
}

/// One binary datagram (docs/formats.md §Ingest, Binary) of one complete epoch with exact ranges.
std::vector<uint8_t> binary_epoch(const std::string& tag, double t, double x = 4.0, double y = 3.0,
                                  double z = 1.2) {
  std::vector<uint8_t> b = {'R', 'T', 'L', 'W', 1, 0, 1, 0};
  const auto put = [&](const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);  // the test hosts are little-endian, as the format
  };
  put(&t, 8);
  b.push_back(static_cast<uint8_t>(tag.size()));
  put(tag.data(), tag.size());
  b.push_back(1);  // complete
  b.push_back(static_cast<uint8_t>(kAnchors.size()));
  b.push_back(0);
  b.push_back(0);
  for (size_t i = 0; i < kAnchors.size(); ++i) {
    const auto index = static_cast<uint16_t>(i);
    const float range = static_cast<float>(range_to(kAnchors[i], x, y, z)), sigma = 0.05f;
    put(&index, 2);
    put(&range, 4);
    put(&sigma, 4);
  }
  return b;
}

// ---------------------------------------------------------------------------------------------------
// Talking to the server

/// The server under test; port() == 0 if it did not start.
std::unique_ptr<ServeProcess> start(const std::string& config, std::vector<std::string> extra = {},
                                    const ServeProcessOptions& options = {}) {
  std::vector<std::string> args{"--config", config};
  args.insert(args.end(), extra.begin(), extra.end());
  return std::make_unique<ServeProcess>(std::move(args), options, std::chrono::seconds(20));
}

/// The UDP port from the start-up line "..., UDP ingest on port N".
unsigned short udp_port(ServeProcess& server) {
  const std::string key = "UDP ingest on port ";
  if (!server.wait_output(key, 5000ms)) return 0;
  server.wait_output("\n", 1000ms);
  const size_t at = server.output().find(key);
  return static_cast<unsigned short>(std::atoi(server.output().c_str() + at + key.size()));
}

/// A TCP connection to 127.0.0.1 that sends bytes exactly as given (like curl --path-as-is).
class RawConn {
 public:
  explicit RawConn(unsigned short port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd_ >= 0 && ::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      ::close(fd_);
      fd_ = -1;
    }
  }
  ~RawConn() { close(); }
  RawConn(const RawConn&) = delete;
  RawConn& operator=(const RawConn&) = delete;

  bool ok() const { return fd_ >= 0; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  bool send(std::string_view bytes) {
    while (fd_ >= 0 && !bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<size_t>(n));
    }
    return fd_ >= 0;
  }
  /// Reads until `done(data())`, the peer closes, `timeout` passes or `max_bytes` have arrived.
  template <class F>
  void read_until(F done, std::chrono::milliseconds timeout, size_t max_bytes = 1 << 20) {
    const auto until = Clock::now() + timeout;
    while (fd_ >= 0 && !closed_ && !done(data_) && data_.size() < max_bytes && Clock::now() < until) {
      pollfd p{fd_, POLLIN, 0};
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()).count();
      if (::poll(&p, 1, static_cast<int>(std::max<int64_t>(1, left))) <= 0) continue;
      char buf[16384];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      data_.append(buf, static_cast<size_t>(n));
    }
  }
  const std::string& data() const { return data_; }
  bool peer_closed() const { return closed_; }

 private:
  int fd_ = -1;
  bool closed_ = false;
  std::string data_;
};

struct RawResponse {
  bool complete = false;  ///< the status line, the headers and the whole body (by Content-Length) are there
  int status = 0;
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;
  size_t end = 0;  ///< offset after this response in the raw bytes
};

/// Parses one HTTP/1.1 response starting at `from`; `head`: a response to HEAD, which has no body.
RawResponse parse_response(const std::string& raw, size_t from = 0, bool head = false) {
  RawResponse r;
  const size_t header_end = raw.find("\r\n\r\n", from);
  if (header_end == std::string::npos || raw.compare(from, 5, "HTTP/") != 0) return r;
  const size_t sp = raw.find(' ', from);
  if (sp == std::string::npos || sp > header_end) return r;
  r.status = std::atoi(raw.c_str() + sp + 1);
  size_t line = raw.find("\r\n", from) + 2;
  while (line < header_end) {
    const size_t eol = raw.find("\r\n", line);
    const size_t colon = raw.find(':', line);
    if (colon != std::string::npos && colon < eol) {
      std::string name = raw.substr(line, colon - line);
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      size_t v = colon + 1;
      while (v < eol && raw[v] == ' ') ++v;
      r.headers[name] = raw.substr(v, eol - v);
    }
    line = eol + 2;
  }
  const size_t body_at = header_end + 4;
  size_t length = 0;
  if (!head && r.headers.count("content-length")) length = std::stoul(r.headers["content-length"]);
  if (raw.size() - body_at < length) return r;
  r.body = raw.substr(body_at, length);
  r.end = body_at + length;
  r.complete = true;
  return r;
}

/// One request line sent byte for byte ("GET <target> HTTP/1.1"), the connection closed after it.
RawResponse raw_get(unsigned short port, const std::string& target, size_t* received = nullptr,
                    std::chrono::milliseconds timeout = 5000ms) {
  RawConn c(port);
  if (!c.ok()) return {};
  c.send("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  c.read_until([](const std::string& d) { return parse_response(d).complete; }, timeout);
  if (received) *received = c.data().size();
  return parse_response(c.data());
}

using Headers = std::vector<std::pair<std::string, std::string>>;

/// One HTTP/1.1 request with a deadline, so that a server that hangs fails the test instead of
/// blocking it (tests/serve/http_test_client.hpp waits for ever). status 0 = no complete answer.
HttpResult http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body = "", const Headers& headers = {},
                std::chrono::milliseconds timeout = 10000ms) {
  HttpResult out;
  RawConn c(port);
  if (!c.ok()) return out;
  std::string req = method + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
  for (const auto& [k, v] : headers) req += k + ": " + v + "\r\n";
  if (!body.empty() || method == "POST") req += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  req += "\r\n" + body;
  if (!c.send(req)) return out;
  const bool head = method == "HEAD";
  c.read_until([&](const std::string& d) { return parse_response(d, 0, head).complete; }, timeout,
               256u << 20);
  RawResponse r = parse_response(c.data(), 0, head);
  if (!r.complete) return out;
  out.status = r.status;
  out.body = std::move(r.body);
  out.content_type = r.headers["content-type"];
  return out;
}
HttpResult get(unsigned short port, const std::string& target) { return http(port, "GET", target); }

std::optional<json> get_json(unsigned short port, const std::string& target, int* status = nullptr) {
  const HttpResult r = get(port, target);
  if (status) *status = r.status;
  if (r.status != 200) return std::nullopt;
  json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded()) return std::nullopt;
  return j;
}

HttpResult post_lines(unsigned short port, const std::string& body, const Headers& headers = {}) {
  return http(port, "POST", "/api/ingest", body, headers);
}

/// counters.<group>.<name> of /api/health; -1 if health did not answer 200 or the counter is missing.
int64_t counter(const json& health, const char* group, const char* name) {
  const auto c = health.find("counters");
  if (c == health.end() || !c->contains(group)) return -1;
  const json& g = (*c)[group];
  if (!g.contains(name) || !g[name].is_number()) return -1;
  return g[name].get<int64_t>();
}
int64_t counter(const std::optional<json>& health, const char* group, const char* name) {
  return health ? counter(*health, group, name) : -1;
}
std::string counter_text(const std::optional<json>& health, const char* group, const char* name) {
  if (!health || !health->contains("counters")) return "<no health>";
  const json& c = (*health)["counters"];
  if (!c.contains(group) || !c[group].contains(name) || !c[group][name].is_string()) return "<missing>";
  return c[group][name].get<std::string>();
}

/// Polls `done` every 50 ms until it holds or `timeout` passes.
template <class F>
bool wait_until(F done, std::chrono::milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  for (;;) {
    if (done()) return true;
    if (Clock::now() >= until) return false;
    std::this_thread::sleep_for(50ms);
  }
}

/// The health counters once `done(health)` holds (or the last ones after `timeout`).
template <class F>
std::optional<json> health_when(unsigned short port, F done, std::chrono::milliseconds timeout = 5000ms) {
  std::optional<json> h;
  wait_until(
      [&] {
        h = get_json(port, "/api/health");
        return h && done(*h);
      },
      timeout);
  return h;
}

class UdpSender {
 public:
  explicit UdpSender(unsigned short port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    to_.sin_family = AF_INET;
    to_.sin_port = htons(port);
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~UdpSender() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  bool send(const void* data, size_t size) {
    return ::sendto(fd_, data, size, 0, reinterpret_cast<const sockaddr*>(&to_), sizeof to_) ==
           static_cast<ssize_t>(size);
  }
  bool send(const std::string& text) { return send(text.data(), text.size()); }
  bool send(const std::vector<uint8_t>& bytes) { return send(bytes.data(), bytes.size()); }

 private:
  int fd_;
  sockaddr_in to_{};
};

/// A shell command's stdout.
std::string shell(const std::string& command) {
  std::string out;
  FILE* p = ::popen(command.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

/// Runs SQL through the sqlite3 CLI on `db`; its output.
std::string sqlite(const std::filesystem::path& db, const std::string& sql, const std::string& name) {
  const auto script = write_file("serve-security-" + name + ".sql", sql);
  return shell("sqlite3 " + db.string() + " < " + script.string() + " 2>&1");
}

/// user + system CPU time of a process, s (from /proc/PID/stat).
double cpu_seconds(pid_t pid) {
  const std::string stat = slurp("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return -1.0;
  std::vector<std::string> fields;
  size_t pos = paren + 2;
  while (pos < stat.size()) {
    const size_t sp = stat.find(' ', pos);
    fields.push_back(stat.substr(pos, sp == std::string::npos ? std::string::npos : sp - pos));
    if (sp == std::string::npos) break;
    pos = sp + 1;
  }
  if (fields.size() < 13) return -1.0;
  // fields[0] is the state (field 3 of proc(5)); utime and stime are fields 14 and 15
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  return (std::stod(fields[11]) + std::stod(fields[12])) / ticks;
}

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
// 4. and 5. The history: a row no ingest accepts today, corrupt pages

std::string history_config(const std::filesystem::path& db) {
  return site_config("", "history: {path: \"" + db.string() + "\"}\n");
}

TEST(ServeSecurity, HistoryRowWithANonUtf8TagIsSkippedAtRestore) {
  const auto dir = scratch_dir("serve-security-history-utf8");
  const auto db = dir / "h.db";
  const std::string cfg = config_file("history-utf8", history_config(db));
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    ASSERT_EQ(post_lines(first->port(), epoch_line("T1", 1000.0)).status, 200);
    ASSERT_TRUE(
        health_when(first->port(), [](const json& j) { return counter(j, "history", "committed") >= 1; }));
    ASSERT_EQ(first->terminate(), 0);
  }
  const std::string now = num(std::floor(static_cast<double>(std::time(nullptr))));
  const std::string out =
      sqlite(db,
             "INSERT INTO fixes(tag, t, x, y, z, cov_xx, cov_xy, cov_xz, cov_yy, cov_yz, cov_zz, "
             "floor, method, flags, n_meas, residual, iterations, anchors, stored) VALUES "
             "(CAST(X'54FFFE' AS TEXT), 1001, 1, 2, 3, 0.01, 0, 0, 0.01, 0, 0.01, -1, 'gn', 0, 5, "
             "0.01, 3, 'A0|A1|A2|A3|A4', " +
                 now + ");\nSELECT count(*) FROM fixes WHERE tag = CAST(X'54FFFE' AS TEXT);\n",
             "history-utf8");
  ASSERT_EQ(out, "1\n") << "sqlite3: " << out;

  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << server->output();
  int status = 0;
  const auto h = get_json(server->port(), "/api/health", &status);
  EXPECT_EQ(status, 200) << "the first GET /api/health after restoring the bad row";
  EXPECT_EQ(counter(h, "history", "restore_skipped"), 1);
  const HttpResult tags = get(server->port(), "/api/tags");
  EXPECT_EQ(tags.status, 200);
  const json t = json::parse(tags.body, nullptr, false);
  ASSERT_TRUE(t.is_array()) << tags.body;
  ASSERT_EQ(t.size(), 1u) << tags.body;
  EXPECT_EQ(t[0]["id"], "T1");
  EXPECT_EQ(get(server->port(), "/api/history?limit=100000").status, 200);
  EXPECT_TRUE(server->alive());
  EXPECT_EQ(server->terminate(), 0);
}

TEST(ServeSecurity, CorruptHistoryPagesAnswer503AndTheServerGoesOn) {
  const auto dir = scratch_dir("serve-security-history-corrupt");
  const auto db = dir / "h.db";
  const std::string cfg = config_file("history-corrupt", history_config(db));
  constexpr int kFixes = 21000;
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    std::string body;
    for (int i = 0; i < kFixes; ++i) {
      body += epoch_line("T1", 1000.0 + 0.25 * i) + "\n";
      if (body.size() > 800000 || i + 1 == kFixes) {
        const HttpResult r = post_lines(first->port(), body);
        ASSERT_EQ(r.status, 200) << r.body;
        body.clear();
      }
    }
    const auto h = health_when(
        first->port(), [](const json& j) { return counter(j, "history", "committed") >= 20000; }, 30000ms);
    ASSERT_GE(counter(h, "history", "committed"), 20000) << (h ? h->dump() : "");
    ASSERT_EQ(first->terminate(), 0);
  }
  // Everything in the main file, then the table's leaf pages (a full scan reads every one of them).
  sqlite(db, "PRAGMA wal_checkpoint(TRUNCATE);\n", "checkpoint");
  const int page_size = std::atoi(sqlite(db, "PRAGMA page_size;\n", "page-size").c_str());
  ASSERT_GE(page_size, 512);
  std::vector<long> leaves;
  {
    const std::string list =
        sqlite(db, "SELECT pageno FROM dbstat WHERE name = 'fixes' AND pagetype = 'leaf' ORDER BY pageno;\n",
               "leaves");
    size_t pos = 0;
    while (pos < list.size()) {
      const size_t eol = list.find('\n', pos);
      const long p = std::atol(list.substr(pos, eol - pos).c_str());
      if (p > 0) leaves.push_back(p);
      if (eol == std::string::npos) break;
      pos = eol + 1;
    }
  }
  ASSERT_GE(leaves.size(), 40u) << "the table should span many pages";
  {
    std::fstream f(db, std::ios::in | std::ios::out | std::ios::binary);
    ASSERT_TRUE(f);
    const std::string garbage(static_cast<size_t>(page_size), '\xff');
    for (size_t k = leaves.size() / 2 - 4; k < leaves.size() / 2 + 4; ++k) {
      f.seekp(static_cast<std::streamoff>(leaves[k] - 1) * page_size);
      f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
    }
    ASSERT_TRUE(f);
  }

  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << "the server did not start on the damaged history\n" << server->output();
  // limit: the largest the API takes (100 000, docs/server.md) is far above the 21 000 rows: a full scan
  const HttpResult all = get(server->port(), "/api/history?limit=100000");
  EXPECT_EQ(all.status, 503) << all.body.substr(0, 300);
  EXPECT_FALSE(json::parse(all.body, nullptr, false).is_discarded()) << all.body.substr(0, 300);
  ASSERT_TRUE(server->alive()) << server->output();
  const HttpResult one = get(server->port(), "/api/history?tag=T1&limit=100000");
  EXPECT_EQ(one.status, 503) << one.body.substr(0, 300);
  int status = 0;
  const auto h = get_json(server->port(), "/api/health", &status);
  EXPECT_EQ(status, 200);
  EXPECT_GE(counter(h, "history", "api_errors"), 1);
  // and it goes on working: new fixes come in and are served
  EXPECT_EQ(post_lines(server->port(), epoch_line("T2", 9000.0)).status, 200);
  EXPECT_TRUE(wait_until([&] { return get(server->port(), "/api/tags/T2").status == 200; }, 5000ms));
  EXPECT_TRUE(server->alive());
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
    EXPECT_NE(get(port, target + "?token=t0k3n").status, 401);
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
TEST(ServeSecurity, RestoredTagsAreEvictedAfterTagTimeoutToo) {
  const auto dir = scratch_dir("serve-security-evict-restored");
  const std::string cfg = config_file(
      "evict-restored",
      site_config("", "ingest: {tag_timeout: 1}\nhistory: {path: \"" + (dir / "h.db").string() + "\"}\n"));
  {
    auto first = start(cfg);
    ASSERT_NE(first->port(), 0) << first->output();
    ASSERT_EQ(post_lines(first->port(), epoch_line("R1", 1000.0)).status, 200);
    ASSERT_TRUE(
        health_when(first->port(), [](const json& j) { return counter(j, "history", "committed") >= 1; }));
    ASSERT_EQ(first->terminate(), 0);
  }
  auto server = start(cfg);
  ASSERT_NE(server->port(), 0) << server->output();
  const auto started = Clock::now();
  const auto t = get_json(server->port(), "/api/tags");
  ASSERT_TRUE(t);
  ASSERT_EQ(t->size(), 1u) << "R1 was not restored";
  size_t left = 1;
  const bool gone = wait_until(
      [&] {
        const auto now = get_json(server->port(), "/api/tags");
        left = now ? now->size() : 99;
        return left == 0;
      },
      std::chrono::duration_cast<std::chrono::milliseconds>(started + 3s - Clock::now()));
  EXPECT_TRUE(gone) << "the restored tag is still in /api/tags 3 s after start-up (tag_timeout 1 s)";
  EXPECT_EQ(server->terminate(), 0);
}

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
