// UDP ingest: one socket on the server's io_context receiving measurement datagrams from anchors,
// gateways or `rtls loadgen`. A datagram whose first non-blank byte is '{' is JSON lines, one that
// starts with the binary magic is binary (docs/formats.md §Ingest); anything else is counted as
// unrecognised. Every decoded message goes to the sink on the thread that runs the io_context;
// counters() may be called from any thread.
#pragma once

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/serve/wire.hpp"

namespace rtls::serve {

struct UdpIngestOptions {
  std::string address = "127.0.0.1";  ///< numeric IPv4/IPv6 address to bind
  uint16_t port = 0;                  ///< 0 = an ephemeral port (see UdpIngest::port())
  /// SO_RCVBUF request, bytes (0 = the system default). Beyond net.core.rmem_max it needs
  /// CAP_NET_ADMIN (SO_RCVBUFFORCE); counters().receive_buffer says what the kernel granted.
  int receive_buffer = 4 << 20;
  std::vector<std::string> allow = {};  ///< source networks accepted (address_filter.hpp); empty = any
  /// Called on the I/O thread after a burst of datagrams with rejections, with the latest one's text.
  std::function<void(const std::string&)> on_rejected = {};
};

struct UdpCounters {
  uint64_t datagrams = 0;     ///< received
  uint64_t bytes = 0;         ///< payload bytes received
  uint64_t json = 0;          ///< datagrams taken as JSON lines
  uint64_t binary = 0;        ///< datagrams taken as binary
  uint64_t unrecognised = 0;  ///< neither (also counted as one malformed message in `decode`)
  uint64_t receive_errors = 0;
  uint64_t kernel_drops = 0;    ///< datagrams the kernel dropped: receive buffer full (SO_RXQ_OVFL)
  uint64_t denied = 0;          ///< datagrams from a source outside `allow` (dropped unread)
  uint64_t receive_buffer = 0;  ///< bytes the kernel granted (getsockopt SO_RCVBUF)
  DecodeCounts decode;
};

class UdpIngest {
 public:
  using Sink = std::function<void(WireMessage&)>;

  /// Binds the socket (throws boost::system::system_error naming the address if it cannot) and starts
  /// receiving once the io_context runs. The anchors are copied: the binary indices and JSON ids are
  /// resolved against this set.
  UdpIngest(boost::asio::io_context& io, const UdpIngestOptions& options, AnchorSet anchors, Sink sink);
  ~UdpIngest();
  UdpIngest(const UdpIngest&) = delete;
  UdpIngest& operator=(const UdpIngest&) = delete;

  /// The bound port (the ephemeral one when options.port was 0).
  uint16_t port() const;
  /// Closes the socket; pending receives end. Safe to call from any thread, more than once.
  void stop();
  /// A consistent snapshot of the counters.
  UdpCounters counters() const;

  /// Decodes one datagram as the socket would (also the POST /api/ingest and MQTT paths): JSON or
  /// binary by its first byte, counted into `counters`.
  static void decode_datagram(std::span<const uint8_t> data, const AnchorSet& anchors, const Sink& sink,
                              UdpCounters& counters);

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace rtls::serve
