// A small HTTP and WebSocket client for the server tests (real sockets, real server). Boost.Beast stays in
// http_test_client.cpp: its templates, instantiated in every test file that included them, were most of
// those files' compile time.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rtls::test {

using Headers = std::vector<std::pair<std::string, std::string>>;

struct HttpResult {
  int status = 0;  ///< 0 = no answer (connection refused or closed)
  std::string body;
  std::string content_type;
};

HttpResult http_request(unsigned short port, const std::string& method, const std::string& target,
                        const std::string& body = "", const Headers& headers = {});

inline HttpResult http_get(unsigned short port, const std::string& target) {
  return http_request(port, "GET", target);
}

/// Sends one datagram to 127.0.0.1:port (the server's UDP ingest).
void udp_send(unsigned short port, const std::string& datagram);
void udp_send(unsigned short port, const std::vector<uint8_t>& datagram);

/// Writes raw bytes on a new TCP connection and returns what one read brings back.
std::string tcp_exchange(unsigned short port, const std::string& bytes);

/// What a WebSocket client does once connected; WsClient and WssClient (https_test_client.hpp) connect.
class WsConnection {
 public:
  virtual ~WsConnection() = default;
  virtual bool send(const std::string& text) = 0;
  /// The next text message, or nothing after `timeout` (the connection is then unusable).
  virtual std::optional<std::string> read(std::chrono::milliseconds timeout) = 0;
  bool connected = false;
};

/// A connected WebSocket's handle (WsClient, WssClient in https_test_client.hpp).
class WsHandle {
 public:
  bool connected() const { return c_->connected; }
  bool send(const std::string& text) { return c_->send(text); }
  std::optional<std::string> read(std::chrono::milliseconds timeout) { return c_->read(timeout); }

 protected:
  WsHandle() = default;
  ~WsHandle();
  WsHandle(WsHandle&&) noexcept;
  std::unique_ptr<WsConnection> c_;
};

class WsClient : public WsHandle {
 public:
  /// Connects and upgrades; connected() says whether it worked.
  explicit WsClient(unsigned short port, const std::string& target = "/ws");
};

}  // namespace rtls::test
