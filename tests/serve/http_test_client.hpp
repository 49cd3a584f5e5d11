// A small HTTP and WebSocket client on Boost.Beast for the server tests (real sockets, real server).
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rtls::test {

struct HttpResult {
  int status = 0;  ///< 0 = no answer (connection refused or closed)
  std::string body;
  std::string content_type;
};

inline HttpResult http_request(unsigned short port, const std::string& method, const std::string& target,
                               const std::string& body = "",
                               const std::vector<std::pair<std::string, std::string>>& headers = {}) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  HttpResult out;
  beast::error_code ec;
  stream.socket().connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
  if (ec) return out;
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, "127.0.0.1");
  for (const auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  http::write(stream, req, ec);
  if (ec) return out;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 << 20);
  http::read(stream, buffer, parser, ec);
  if (ec) return out;
  const auto& res = parser.get();
  out.status = static_cast<int>(res.result_int());
  out.body = res.body();
  out.content_type = std::string(res[http::field::content_type]);
  return out;
}

inline HttpResult http_get(unsigned short port, const std::string& target) {
  return http_request(port, "GET", target);
}

/// A WebSocket client over NextLayer (beast::tcp_stream, or an SSL stream in https_test_client.hpp):
/// the derived class connects; this one sends and reads with a timeout.
template <class NextLayer>
class BasicWsClient {
 public:
  bool connected() const { return connected_; }
  bool send(const std::string& text) {
    boost::beast::error_code ec;
    ws_.text(true);
    ws_.write(boost::asio::buffer(text), ec);
    return !ec;
  }
  /// The next text message, or nothing after `timeout`.
  std::optional<std::string> read(std::chrono::milliseconds timeout) {
    std::optional<std::string> out;
    bool done = false;
    ws_.async_read(buffer_, [&](boost::beast::error_code ec, size_t) {
      done = true;
      if (!ec) out = boost::beast::buffers_to_string(buffer_.data());
      buffer_.consume(buffer_.size());
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {  // cancel the read and let its handler run
      boost::beast::get_lowest_layer(ws_).cancel();
      io_.restart();
      io_.run_for(std::chrono::milliseconds(500));
      connected_ = false;  // a cancelled WebSocket read leaves the stream unusable
    }
    return out;
  }

 protected:
  template <class... Args>
  explicit BasicWsClient(Args&... args) : ws_(io_, args...) {}
  boost::asio::io_context io_;
  boost::beast::websocket::stream<NextLayer> ws_;
  boost::beast::flat_buffer buffer_;
  bool connected_ = false;
};

class WsClient : public BasicWsClient<boost::beast::tcp_stream> {
 public:
  /// Connects and upgrades; connected() says whether it worked.
  explicit WsClient(unsigned short port, const std::string& target = "/ws") {
    boost::beast::error_code ec;
    boost::beast::get_lowest_layer(ws_).socket().connect({boost::asio::ip::make_address("127.0.0.1"), port},
                                                         ec);
    if (!ec) ws_.handshake("127.0.0.1", target, ec);
    connected_ = !ec;
  }
};

}  // namespace rtls::test
