#include "support/https_test_client.hpp"

#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>

#include "support/beast_client.hpp"

namespace rtls::test {

namespace {

boost::asio::ssl::context client_context(const std::filesystem::path& ca) {
  boost::asio::ssl::context ctx(boost::asio::ssl::context::tls_client);
  ctx.load_verify_file(ca.string());
  ctx.set_verify_mode(boost::asio::ssl::verify_peer);
  return ctx;
}

using TlsStream = boost::beast::ssl_stream<boost::beast::tcp_stream>;

// First base of WssConnection: the SSL context must exist before the stream that refers to it.
struct ClientTlsContext {
  explicit ClientTlsContext(const std::filesystem::path& ca) : ctx(client_context(ca)) {}
  boost::asio::ssl::context ctx;
};

class WssConnection final : private ClientTlsContext, public BeastWs<TlsStream> {
 public:
  explicit WssConnection(const std::filesystem::path& ca) : ClientTlsContext(ca), BeastWs(ctx) {}
};

}  // namespace

HttpsResult https_request(unsigned short port, const std::filesystem::path& ca, const std::string& method,
                          const std::string& target, const std::string& body, const Headers& headers,
                          const std::string& host) {
  boost::asio::io_context io;
  auto ctx = client_context(ca);
  TlsStream stream(io, ctx);
  HttpsResult out;
  boost::beast::error_code ec;
  boost::beast::get_lowest_layer(stream).expires_after(std::chrono::seconds(10));
  boost::beast::get_lowest_layer(stream).socket().connect(loopback(port), ec);
  if (ec) return out;
  stream.set_verify_callback(boost::asio::ssl::host_name_verification(host));
  stream.handshake(boost::asio::ssl::stream_base::client, ec);
  if (ec) return out;
  out.handshake = true;
  static_cast<HttpResult&>(out) = exchange(stream, host, method, target, body, headers,
                                           boost::beast::http::field::strict_transport_security, &out.hsts);
  return out;
}

WssClient::WssClient(unsigned short port, const std::filesystem::path& ca, const std::string& host) {
  auto c = std::make_unique<WssConnection>(ca);
  auto& ws = c->ws;
  boost::beast::error_code ec;
  boost::beast::get_lowest_layer(ws).socket().connect(loopback(port), ec);
  if (!ec) {
    ws.next_layer().set_verify_callback(boost::asio::ssl::host_name_verification(host));
    ws.next_layer().handshake(boost::asio::ssl::stream_base::client, ec);
  }
  if (!ec) ws.handshake(host, "/ws", ec);
  c->connected = !ec;
  c_ = std::move(c);
}

}  // namespace rtls::test
