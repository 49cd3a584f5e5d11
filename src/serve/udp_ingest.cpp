// UDP ingest on Boost.Asio: one outstanding async_receive_from at a time into a datagram-sized buffer
// that is reused, decoded in place, counters folded in under a mutex once per datagram.
#include "rtls/serve/udp_ingest.hpp"

#include <fmt/format.h>

#include <array>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>
#include <mutex>

#include "wire_validate.hpp"

namespace rtls::serve {

namespace asio = boost::asio;
using asio::ip::udp;

struct UdpIngest::Impl : std::enable_shared_from_this<UdpIngest::Impl> {
  Impl(asio::io_context& io, AnchorSet a, Sink s) : socket(io), anchors(std::move(a)), sink(std::move(s)) {}

  void receive() {
    socket.async_receive_from(asio::buffer(buffer), sender,
                              [self = shared_from_this()](const boost::system::error_code& ec, size_t n) {
                                self->on_receive(ec, n);
                              });
  }

  void on_receive(const boost::system::error_code& ec, size_t n) {
    if (ec == asio::error::operation_aborted || !socket.is_open()) return;
    UdpCounters local;
    if (ec) {
      // Linux reports an ICMP error of an earlier send here; the socket stays usable.
      ++local.receive_errors;
    } else {
      decode_datagram(std::span<const uint8_t>(buffer.data(), n), anchors, sink, local);
    }
    {
      const std::lock_guard lock(mutex);
      counters.datagrams += local.datagrams;
      counters.bytes += local.bytes;
      counters.json += local.json;
      counters.binary += local.binary;
      counters.unrecognised += local.unrecognised;
      counters.receive_errors += local.receive_errors;
      counters.decode.add(local.decode);
    }
    receive();
  }

  udp::socket socket;
  udp::endpoint sender;
  // One byte more than the largest legal datagram, so that an oversized one (IPv6 jumbo, loopback
  // with a large MTU) shows up as too large instead of silently cut.
  std::array<uint8_t, kMaxDatagram + 1> buffer{};
  AnchorSet anchors;
  Sink sink;
  mutable std::mutex mutex;
  UdpCounters counters;
};

UdpIngest::UdpIngest(asio::io_context& io, const UdpIngestOptions& options, AnchorSet anchors, Sink sink)
    : impl_(std::make_shared<Impl>(io, std::move(anchors), std::move(sink))) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(options.address, ec);
  if (ec) throw boost::system::system_error(ec, "UDP ingest: bad address '" + options.address + "'");
  const udp::endpoint endpoint(address, options.port);
  auto& s = impl_->socket;
  s.open(endpoint.protocol());
  if (options.receive_buffer > 0) {
    s.set_option(asio::socket_base::receive_buffer_size(options.receive_buffer), ec);  // best effort
  }
  s.bind(endpoint, ec);
  if (ec)
    throw boost::system::system_error(
        ec, fmt::format("UDP ingest: cannot bind {}:{}", options.address, options.port));
  impl_->receive();
}

UdpIngest::~UdpIngest() { stop(); }

uint16_t UdpIngest::port() const {
  boost::system::error_code ec;
  const auto ep = impl_->socket.local_endpoint(ec);
  return ec ? 0 : ep.port();
}

void UdpIngest::stop() {
  // Closing on the socket's own executor keeps it off the handler that may be running.
  asio::post(impl_->socket.get_executor(), [impl = impl_] {
    boost::system::error_code ec;
    impl->socket.close(ec);
  });
}

UdpCounters UdpIngest::counters() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->counters;
}

void UdpIngest::decode_datagram(std::span<const uint8_t> data, const AnchorSet& anchors, const Sink& sink,
                                UdpCounters& counters) {
  ++counters.datagrams;
  counters.bytes += data.size();
  const auto call = [](void* context, WireMessage& m) { (*static_cast<const Sink*>(context))(m); };
  void* context = const_cast<Sink*>(&sink);  // WireSink's context is void*; the sink is only called
  size_t first = 0;
  while (first < data.size() &&
         (data[first] == ' ' || data[first] == '\t' || data[first] == '\r' || data[first] == '\n'))
    ++first;
  if (first < data.size() && data[first] == '{') {
    ++counters.json;
    if (data.size() > kMaxDatagram) {
      detail::count_rejection(counters.decode, WireStatus::kTooLarge, "datagram",
                              fmt::format("{} bytes is above the limit of {}", data.size(), kMaxDatagram));
      return;
    }
    const std::string_view text(reinterpret_cast<const char*>(data.data()), data.size());
    decode_json_lines(text, anchors, call, context, counters.decode);
  } else if (is_binary_wire(data)) {
    ++counters.binary;
    decode_binary(data, anchors, call, context, counters.decode);
  } else {
    ++counters.unrecognised;
    detail::count_rejection(
        counters.decode, WireStatus::kMalformed, "datagram",
        fmt::format("{} bytes, neither JSON lines ('{{') nor binary (magic 'RTLW')", data.size()));
  }
}

}  // namespace rtls::serve
