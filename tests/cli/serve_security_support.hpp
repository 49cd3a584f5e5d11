// Helpers of the `rtls serve` security tests (serve_security_*_test.cpp): the lab site and its
// measurements, raw HTTP and UDP clients that send bytes exactly as given, health counters.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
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
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "support/http_test_client.hpp"
#include "support/serve_process.hpp"

namespace rtls::test::security {

using nlohmann::json;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------------
// The site, configs and measurements

struct AnchorPos {
  const char* id;
  double x, y, z;
};
inline constexpr std::array<AnchorPos, 5> kAnchors{
    {{"A0", 0, 0, 0.5}, {"A1", 10, 0, 2.5}, {"A2", 10, 10, 0.5}, {"A3", 0, 10, 2.5}, {"A4", 5, 5, 4.0}}};

/// The lab site; `server_extra` goes into the server map (", token: x"), `rest` after everything.
std::string site_config(const std::string& server_extra = "", const std::string& rest = "");
std::string config_file(const std::string& name, const std::string& text);
/// Shortest text that reads back to the same double.
std::string num(double v);
double range_to(const AnchorPos& a, double x, double y, double z);
/// One complete epoch (exact ranges to all five anchors) as a JSON line; t as text ("1e308").
std::string epoch_line(const std::string& tag, const std::string& t, double x = 4.0, double y = 3.0,
                       double z = 1.2);
std::string epoch_line(const std::string& tag, double t);
/// The same epoch as single range measurements, one JSON line each (they go through epoch assembly);
/// the first `count` anchors.
std::string part_lines(const std::string& tag, const std::string& t, size_t count = kAnchors.size());
/// One binary datagram (docs/formats.md §Ingest, Binary) of one complete epoch with exact ranges.
std::vector<uint8_t> binary_epoch(const std::string& tag, double t, double x = 4.0, double y = 3.0,
                                  double z = 1.2);

// ---------------------------------------------------------------------------------------------------
// Talking to the server

/// The server under test; port() == 0 if it did not start.
std::unique_ptr<ServeProcess> start(const std::string& config, std::vector<std::string> extra = {},
                                    const ServeProcessOptions& options = {});
/// The UDP port from the start-up line "..., UDP ingest on port N".
unsigned short udp_port(ServeProcess& server);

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
RawResponse parse_response(const std::string& raw, size_t from = 0, bool head = false);
/// One request line sent byte for byte ("GET <target> HTTP/1.1"), the connection closed after it.
RawResponse raw_get(unsigned short port, const std::string& target, size_t* received = nullptr,
                    std::chrono::milliseconds timeout = 5000ms);

using Headers = std::vector<std::pair<std::string, std::string>>;

/// One HTTP/1.1 request with a deadline, so that a server that hangs fails the test instead of
/// blocking it (tests/serve/http_test_client.hpp waits for ever). status 0 = no complete answer.
HttpResult http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body = "", const Headers& headers = {},
                std::chrono::milliseconds timeout = 10000ms);
HttpResult get(unsigned short port, const std::string& target);
std::optional<json> get_json(unsigned short port, const std::string& target, int* status = nullptr);
HttpResult post_lines(unsigned short port, const std::string& body, const Headers& headers = {});

/// counters.<group>.<name> of /api/health; -1 if health did not answer 200 or the counter is missing.
int64_t counter(const json& health, const char* group, const char* name);
int64_t counter(const std::optional<json>& health, const char* group, const char* name);
std::string counter_text(const std::optional<json>& health, const char* group, const char* name);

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
std::string shell(const std::string& command);
/// Runs SQL through the sqlite3 CLI on `db`; its output.
std::string sqlite(const std::filesystem::path& db, const std::string& sql, const std::string& name);
/// user + system CPU time of a process, s (from /proc/PID/stat).
double cpu_seconds(pid_t pid);

}  // namespace rtls::test::security
