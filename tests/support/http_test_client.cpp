#include "support/http_test_client.hpp"

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>

#include "support/beast_client.hpp"

namespace rtls::test {

HttpResult http_request(unsigned short port, const std::string& method, const std::string& target,
                        const std::string& body, const Headers& headers) {
  boost::asio::io_context io;
  boost::beast::tcp_stream stream(io);
  boost::beast::error_code ec;
  stream.socket().connect(loopback(port), ec);
  if (ec) return {};
  return exchange(stream, "127.0.0.1", method, target, body, headers);
}

namespace {
void send_datagram(unsigned short port, boost::asio::const_buffer datagram) {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket s(io, boost::asio::ip::udp::v4());
  s.send_to(datagram, {boost::asio::ip::make_address("127.0.0.1"), port});
}
}  // namespace

void udp_send(unsigned short port, const std::string& datagram) {
  send_datagram(port, boost::asio::buffer(datagram));
}
void udp_send(unsigned short port, const std::vector<uint8_t>& datagram) {
  send_datagram(port, boost::asio::buffer(datagram));
}

std::string tcp_exchange(unsigned short port, const std::string& bytes) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket s(io);
  s.connect(loopback(port));
  boost::asio::write(s, boost::asio::buffer(bytes));
  std::string buf(4096, '\0');
  boost::system::error_code ec;
  buf.resize(s.read_some(boost::asio::buffer(buf), ec));
  return buf;
}

WsClient::WsClient(unsigned short port, const std::string& target) {
  auto c = std::make_unique<BeastWs<boost::beast::tcp_stream>>();
  boost::beast::error_code ec;
  boost::beast::get_lowest_layer(c->ws).socket().connect(loopback(port), ec);
  if (!ec) c->ws.handshake("127.0.0.1", target, ec);
  c->connected = !ec;
  c_ = std::move(c);
}

WsHandle::~WsHandle() = default;
WsHandle::WsHandle(WsHandle&&) noexcept = default;

}  // namespace rtls::test
