// Boost.Beast code that http_test_client.cpp and https_test_client.cpp share (their only includers).
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <string>

#include "support/http_test_client.hpp"

namespace rtls::test {

inline boost::asio::ip::tcp::endpoint loopback(unsigned short port) {
  return {boost::asio::ip::make_address("127.0.0.1"), port};
}

/// One request on a connected stream; the response's header `extra` is copied into *extra_value.
template <class Stream>
HttpResult exchange(Stream& stream, const std::string& host, const std::string& method,
                    const std::string& target, const std::string& body, const Headers& headers,
                    boost::beast::http::field extra = {}, std::string* extra_value = nullptr) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  HttpResult out;
  beast::error_code ec;
  http::request<http::string_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, host);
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
  if (extra_value) *extra_value = std::string(res[extra]);
  return out;
}

/// A WebSocket over NextLayer (beast::tcp_stream or an SSL stream); whoever makes it connects ws.
template <class NextLayer>
class BeastWs : public WsConnection {
 public:
  template <class... Args>
  explicit BeastWs(Args&... args) : ws(io, args...) {}

  bool send(const std::string& text) override {
    boost::beast::error_code ec;
    ws.text(true);
    ws.write(boost::asio::buffer(text), ec);
    return !ec;
  }

  std::optional<std::string> read(std::chrono::milliseconds timeout) override {
    std::optional<std::string> out;
    bool done = false;
    ws.async_read(buffer, [&](boost::beast::error_code ec, size_t) {
      done = true;
      if (!ec) out = boost::beast::buffers_to_string(buffer.data());
      buffer.consume(buffer.size());
    });
    io.restart();
    io.run_for(timeout);
    if (!done) {  // cancel the read and let its handler run
      boost::beast::get_lowest_layer(ws).cancel();
      io.restart();
      io.run_for(std::chrono::milliseconds(500));
      connected = false;  // a cancelled WebSocket read leaves the stream unusable
    }
    return out;
  }

  boost::asio::io_context io;
  boost::beast::websocket::stream<NextLayer> ws;
  boost::beast::flat_buffer buffer;
};

}  // namespace rtls::test
