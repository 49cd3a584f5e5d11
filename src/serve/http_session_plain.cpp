// http:// and ws:// connections.
#include "http_session.hpp"

namespace rtls::serve {

void start_plain_session(const std::shared_ptr<HttpServer::Impl>& server,
                         boost::asio::ip::tcp::socket socket) {
  std::make_shared<HttpSession<boost::beast::tcp_stream>>(server, std::move(socket))->run();
}

}  // namespace rtls::serve
