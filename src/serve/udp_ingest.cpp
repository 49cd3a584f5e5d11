// UDP ingest on Boost.Asio: one outstanding async_receive_from at a time into a datagram-sized buffer
// that is reused, decoded in place, counters folded in under a mutex once per datagram.
#include "rtls/serve/udp_ingest.hpp"

#include <fmt/format.h>
#include <linux/sock_diag.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <array>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <optional>

#include "rtls/serve/address_filter.hpp"
#include "wire_validate.hpp"

namespace rtls::serve {

namespace asio = boost::asio;
using asio::ip::udp;

struct UdpIngest::Impl : std::enable_shared_from_this<UdpIngest::Impl> {
  Impl(asio::io_context& io, AnchorSet a, Sink s, const std::vector<std::string>& allow,
       std::function<void(const std::string&)> rejected)
      : socket(io),
        anchors(std::move(a)),
        sink(std::move(s)),
        filter(allow),
        on_rejected(std::move(rejected)) {}

  // Readiness, then recvmsg until the socket is empty (at most a batch, so other handlers on the
  // I/O thread get their turn): one wake-up for many datagrams, the sender's address for the
  // allow-list, and the kernel's drop counter, which async_receive_from cannot deliver.
  void receive() {
    socket.async_wait(
        udp::socket::wait_read,
        [self = shared_from_this()](const boost::system::error_code& ec) { self->on_readable(ec); });
  }

  void on_readable(const boost::system::error_code& ec) {
    if (ec == asio::error::operation_aborted || !socket.is_open()) return;
    UdpCounters local;
    std::optional<uint32_t> overflow;
    if (ec) {
      ++local.receive_errors;
    } else {
      for (int k = 0; k < 256; ++k) {
        sockaddr_storage from{};
        iovec iov{buffer.data(), buffer.size()};
        alignas(cmsghdr) char control[CMSG_SPACE(sizeof(uint32_t))];
        msghdr msg{};
        msg.msg_name = &from;
        msg.msg_namelen = sizeof from;
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control;
        msg.msg_controllen = sizeof control;
        const ssize_t n = ::recvmsg(socket.native_handle(), &msg, MSG_DONTWAIT);
        if (n < 0) {
          if (errno == EAGAIN || errno == EWOULDBLOCK) break;
          // Linux reports an ICMP error of an earlier send here; the socket stays usable.
          ++local.receive_errors;
          continue;
        }
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c))
          if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t v = 0;
            std::memcpy(&v, CMSG_DATA(c), sizeof v);
            overflow = v;
          }
        if (!filter.empty() && !filter.allows(source_address(from))) {
          ++local.denied;
          continue;
        }
        // A datagram larger than the buffer arrives cut (MSG_TRUNC): report it as too large.
        const size_t size = (msg.msg_flags & MSG_TRUNC) ? buffer.size() : static_cast<size_t>(n);
        decode_datagram(std::span<const uint8_t>(buffer.data(), size), anchors, sink, local);
      }
      // The queue is drained now, so every drop of this burst has happened: the socket's own drop
      // counter (SO_MEMINFO) is exact here; SO_RXQ_OVFL only rides on datagrams that got through.
      uint32_t meminfo[SK_MEMINFO_VARS] = {};
      socklen_t len = sizeof meminfo;
      if (::getsockopt(socket.native_handle(), SOL_SOCKET, SO_MEMINFO, meminfo, &len) == 0 &&
          len >= (SK_MEMINFO_DROPS + 1) * sizeof(uint32_t))
        overflow = meminfo[SK_MEMINFO_DROPS];
    }
    {
      const std::lock_guard lock(mutex);
      counters.datagrams += local.datagrams;
      counters.bytes += local.bytes;
      counters.json += local.json;
      counters.binary += local.binary;
      counters.unrecognised += local.unrecognised;
      counters.receive_errors += local.receive_errors;
      counters.denied += local.denied;
      counters.decode.add(local.decode);
      if (overflow) {
        // The kernel's count is a 32-bit total of the socket's life: fold in the difference.
        counters.kernel_drops += static_cast<uint32_t>(*overflow - last_overflow);
        last_overflow = *overflow;
      }
    }
    // Outside the lock: the callback logs. One call per burst, with the latest rejection's text.
    if (on_rejected && local.decode.rejected() > 0) on_rejected(local.decode.last_error);
    receive();
  }

  static asio::ip::address source_address(const sockaddr_storage& from) {
    if (from.ss_family == AF_INET) {
      const auto* a = reinterpret_cast<const sockaddr_in*>(&from);
      return asio::ip::address_v4(ntohl(a->sin_addr.s_addr));
    }
    if (from.ss_family == AF_INET6) {
      const auto* a = reinterpret_cast<const sockaddr_in6*>(&from);
      asio::ip::address_v6::bytes_type b;
      std::memcpy(b.data(), &a->sin6_addr, b.size());
      return asio::ip::address_v6(b);
    }
    return {};
  }

  udp::socket socket;
  // One byte more than the largest legal datagram, so that an oversized one (IPv6 jumbo, loopback
  // with a large MTU) shows up as too large instead of silently cut.
  std::array<uint8_t, kMaxDatagram + 1> buffer{};
  AnchorSet anchors;
  Sink sink;
  AddressFilter filter;
  std::function<void(const std::string&)> on_rejected;  // options.on_rejected
  mutable std::mutex mutex;
  UdpCounters counters;
  uint32_t last_overflow = 0;
};

UdpIngest::UdpIngest(asio::io_context& io, const UdpIngestOptions& options, AnchorSet anchors, Sink sink)
    : impl_(std::make_shared<Impl>(io, std::move(anchors), std::move(sink), options.allow,
                                   options.on_rejected)) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(options.address, ec);
  if (ec) throw boost::system::system_error(ec, "UDP ingest: bad address '" + options.address + "'");
  const udp::endpoint endpoint(address, options.port);
  auto& s = impl_->socket;
  s.open(endpoint.protocol());
  const int fd = s.native_handle();
  if (options.receive_buffer > 0) {
    // Past rmem_max only the FORCE variant (root / CAP_NET_ADMIN) is honoured; otherwise the plain one
    // gives what the system allows. What was granted is reported, not assumed.
    const int want = options.receive_buffer;
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &want, sizeof want) != 0)
      s.set_option(asio::socket_base::receive_buffer_size(want), ec);  // best effort
  }
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one);
  int granted = 0;
  socklen_t len = sizeof granted;
  if (::getsockopt(fd, SOL_SOCKET, SO_RCVBUF, &granted, &len) == 0)
    impl_->counters.receive_buffer = static_cast<uint64_t>(granted);
  s.non_blocking(true, ec);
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
