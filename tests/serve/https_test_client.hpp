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

// First base of WssClient: the SSL context must exist before the stream that refers to it.
struct ClientTlsContext {
  explicit ClientTlsContext(const std::filesystem::path& ca) : ctx(client_context(ca)) {}
  boost::asio::ssl::context ctx;
};

class WssClient : private ClientTlsContext,
                  public BasicWsClient<boost::beast::ssl_stream<boost::beast::tcp_stream>> {
 public:
  WssClient(unsigned short port, const std::filesystem::path& ca, const std::string& host = "localhost")
      : ClientTlsContext(ca), BasicWsClient(ctx) {
    boost::beast::error_code ec;
    boost::beast::get_lowest_layer(ws_).socket().connect({boost::asio::ip::make_address("127.0.0.1"), port},
                                                         ec);
    if (ec) return;
    ws_.next_layer().set_verify_callback(boost::asio::ssl::host_name_verification(host));
    ws_.next_layer().handshake(boost::asio::ssl::stream_base::client, ec);
    if (!ec) ws_.handshake(host, "/ws", ec);
    connected_ = !ec;
  }
};

}  // namespace rtls::test
