// HTTPS and WSS clients for the TLS tests: they verify the server's certificate against the test CA
// (the self-signed certificate itself) and its name, as a browser would.
#pragma once

#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>
#include <filesystem>

#include "serve/http_test_client.hpp"

namespace rtls::test {

struct HttpsResult : HttpResult {
  bool handshake = false;  ///< the TLS handshake (with certificate verification) succeeded
  std::string hsts;        ///< Strict-Transport-Security header
};

inline boost::asio::ssl::context client_context(const std::filesystem::path& ca) {
  boost::asio::ssl::context ctx(boost::asio::ssl::context::tls_client);
  ctx.load_verify_file(ca.string());
  ctx.set_verify_mode(boost::asio::ssl::verify_peer);
  return ctx;
}

inline HttpsResult https_request(unsigned short port, const std::filesystem::path& ca,
                                 const std::string& method, const std::string& target,
                                 const std::string& body = "",
                                 const std::vector<std::pair<std::string, std::string>>& headers = {},
                                 const std::string& host = "localhost") {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  auto ctx = client_context(ca);
  beast::ssl_stream<beast::tcp_stream> stream(io, ctx);
  HttpsResult out;
  beast::error_code ec;
  beast::get_lowest_layer(stream).expires_after(std::chrono::seconds(10));
  beast::get_lowest_layer(stream).socket().connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
  if (ec) return out;
  stream.set_verify_callback(boost::asio::ssl::host_name_verification(host));
  stream.handshake(boost::asio::ssl::stream_base::client, ec);
  if (ec) return out;
  out.handshake = true;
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
  out.hsts = std::string(res[http::field::strict_transport_security]);
  return out;
}

class WssClient {
 public:
  WssClient(unsigned short port, const std::filesystem::path& ca, const std::string& host = "localhost")
      : ctx_(client_context(ca)), ws_(io_, ctx_) {
    boost::beast::error_code ec;
    auto& tcp = boost::beast::get_lowest_layer(ws_);
    tcp.socket().connect({boost::asio::ip::make_address("127.0.0.1"), port}, ec);
    if (ec) return;
    ws_.next_layer().set_verify_callback(boost::asio::ssl::host_name_verification(host));
    ws_.next_layer().handshake(boost::asio::ssl::stream_base::client, ec);
    if (!ec) ws_.handshake(host, "/ws", ec);
    connected_ = !ec;
  }
  bool connected() const { return connected_; }
  bool send(const std::string& text) {
    boost::beast::error_code ec;
    ws_.text(true);
    ws_.write(boost::asio::buffer(text), ec);
    return !ec;
  }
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
    if (!done) {
      boost::beast::get_lowest_layer(ws_).cancel();
      io_.restart();
      io_.run_for(std::chrono::milliseconds(500));
      connected_ = false;
    }
    return out;
  }

 private:
  boost::asio::io_context io_;
  boost::asio::ssl::context ctx_;
  boost::beast::websocket::stream<boost::beast::ssl_stream<boost::beast::tcp_stream>> ws_;
  boost::beast::flat_buffer buffer_;
  bool connected_ = false;
};

}  // namespace rtls::test
