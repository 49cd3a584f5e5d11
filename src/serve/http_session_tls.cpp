// https:// and wss:// connections: the TLS handshake comes first.
#include <boost/beast/ssl.hpp>

#include "http_session.hpp"

namespace rtls::serve {

void start_tls_session(const std::shared_ptr<HttpServer::Impl>& server, boost::asio::ip::tcp::socket socket) {
  std::make_shared<HttpSession<boost::beast::ssl_stream<boost::beast::tcp_stream>>>(server, std::move(socket),
                                                                                    *server->tls)
      ->run();
}

}  // namespace rtls::serve
