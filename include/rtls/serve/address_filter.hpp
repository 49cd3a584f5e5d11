// Source allow-list for datagram ingest: UDP has no authentication, so a site that listens beyond
// loopback names the networks its anchors and gateways send from ("10.1.0.0/16", "192.0.2.7",
// "fd00::/8"). An empty filter allows every source.
#pragma once

#include <array>
#include <boost/asio/ip/address.hpp>
#include <string>
#include <vector>

namespace rtls::serve {

class AddressFilter {
 public:
  /// Throws std::invalid_argument naming the entry if one is not ADDRESS or ADDRESS/PREFIX.
  explicit AddressFilter(const std::vector<std::string>& networks = {});
  bool allows(const boost::asio::ip::address& source) const;
  bool empty() const { return nets_.empty(); }

 private:
  struct Net {
    std::array<unsigned char, 16> bytes{};  ///< IPv4 as v4-mapped IPv6
    int prefix = 128;                       ///< bits, of the 128-bit form
  };
  std::vector<Net> nets_;
};

}  // namespace rtls::serve
