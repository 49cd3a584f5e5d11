#include "rtls/serve/address_filter.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace rtls::serve {
namespace ip = boost::asio::ip;

namespace {

std::array<unsigned char, 16> as_v6_bytes(const ip::address& a) {
  if (a.is_v4()) return ip::make_address_v6(ip::v4_mapped, a.to_v4()).to_bytes();
  return a.to_v6().to_bytes();
}

}  // namespace

AddressFilter::AddressFilter(const std::vector<std::string>& networks) {
  for (const auto& text : networks) {
    const size_t slash = text.find('/');
    boost::system::error_code ec;
    const ip::address a = ip::make_address(text.substr(0, slash), ec);
    if (ec) throw std::invalid_argument(fmt::format("'{}': not an IP address or network", text));
    const int width = a.is_v4() ? 32 : 128;
    int prefix = width;
    if (slash != std::string::npos) {
      const std::string p = text.substr(slash + 1);
      if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos ||
          std::stoi(p) > width)
        throw std::invalid_argument(fmt::format("'{}': prefix must be 0 … {}", text, width));
      prefix = std::stoi(p);
    }
    nets_.push_back({as_v6_bytes(a), a.is_v4() ? prefix + 96 : prefix});
  }
}

bool AddressFilter::allows(const ip::address& source) const {
  if (nets_.empty()) return true;
  ip::address a = source;
  if (a.is_v6() && a.to_v6().is_v4_mapped()) a = ip::make_address_v4(ip::v4_mapped, a.to_v6());
  const auto b = as_v6_bytes(a);
  for (const Net& n : nets_) {
    int bits = n.prefix;
    bool match = true;
    for (size_t i = 0; i < 16 && bits > 0 && match; ++i, bits -= 8) {
      const unsigned mask = bits >= 8 ? 0xffu : (0xffu << (8 - bits)) & 0xffu;
      match = (b[i] & mask) == (n.bytes[i] & mask);
    }
    if (match) return true;
  }
  return false;
}

}  // namespace rtls::serve
