#include "rtls/serve/address_filter.hpp"

#include <gtest/gtest.h>

namespace rtls::serve {
namespace {

namespace ip = boost::asio::ip;

TEST(AddressFilter, NetworksOfBothFamiliesAndV4MappedSources) {
  const AddressFilter f({"10.1.0.0/16", "192.0.2.7", "fd00::/8", "0.0.0.0/32"});
  EXPECT_TRUE(f.allows(ip::make_address("10.1.200.3")));
  EXPECT_FALSE(f.allows(ip::make_address("10.2.0.1")));
  EXPECT_TRUE(f.allows(ip::make_address("192.0.2.7")));
  EXPECT_FALSE(f.allows(ip::make_address("192.0.2.8")));
  EXPECT_TRUE(f.allows(ip::make_address("fd12::1")));
  EXPECT_FALSE(f.allows(ip::make_address("fe80::1")));
  EXPECT_TRUE(f.allows(ip::make_address("::ffff:10.1.2.3")));  // a v4 sender on a dual-stack socket
  EXPECT_FALSE(f.allows(ip::make_address("::ffff:10.2.2.3")));
  EXPECT_TRUE(AddressFilter().allows(ip::make_address("203.0.113.9")));  // empty: any source
  EXPECT_TRUE(AddressFilter({"0.0.0.0/0"}).allows(ip::make_address("203.0.113.9")));
  EXPECT_FALSE(AddressFilter({"0.0.0.0/0"}).allows(ip::make_address("2001:db8::1")));
  EXPECT_TRUE(AddressFilter({"10.1.2.3/31"}).allows(ip::make_address("10.1.2.2")));
  EXPECT_FALSE(AddressFilter({"10.1.2.3/31"}).allows(ip::make_address("10.1.2.4")));
}

TEST(AddressFilter, BadEntriesAreNamed) {
  for (const char* bad : {"10.1.0.0/33", "fd00::/129", "host.example", "10.1.0.0/", "10.1.0.0/x", "/8"}) {
    try {
      AddressFilter f({bad});
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace rtls::serve
