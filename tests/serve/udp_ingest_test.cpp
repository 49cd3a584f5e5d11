// UDP ingest over a real loopback socket: JSON, binary and garbage datagrams decoded and counted.
#include "rtls/serve/udp_ingest.hpp"

#include <gtest/gtest.h>

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <thread>

#include "serve/wire_test_util.hpp"

namespace rtls::test {
namespace {

namespace asio = boost::asio;
using asio::ip::udp;

TEST(UdpIngest, DecodesJsonBinaryAndCountsGarbage) {
  asio::io_context io;
  std::vector<serve::WireMessage> got;
  serve::UdpIngest ingest(io, {}, wire_site(), [&](serve::WireMessage& m) { got.push_back(m); });
  ASSERT_NE(ingest.port(), 0);

  udp::socket tx(io, udp::endpoint(udp::v4(), 0));
  const udp::endpoint to(asio::ip::make_address("127.0.0.1"), ingest.port());
  const std::string json =
      "  {\"t\":1,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"A1\",\"range\":1.5}\n"
      "{\"t\":1,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"nope\",\"range\":1}\n";
  tx.send_to(asio::buffer(json), to);
  std::vector<uint8_t> bin;
  serve::begin_binary(bin);
  serve::append_binary(bin, exact_epoch(), true);
  serve::append_binary(bin, exact_epoch(), false);
  tx.send_to(asio::buffer(bin), to);
  const std::string garbage = "\x01\x02hello";
  tx.send_to(asio::buffer(garbage), to);
  bin.resize(bin.size() - 3);  // the second record truncated
  tx.send_to(asio::buffer(bin), to);

  // Run until all four datagrams are in (bounded: a lost loopback datagram fails, not hangs).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (ingest.counters().datagrams < 4 && std::chrono::steady_clock::now() < deadline)
    io.run_for(std::chrono::milliseconds(10));
  const auto c = ingest.counters();
  EXPECT_EQ(c.datagrams, 4u);
  EXPECT_EQ(c.bytes, json.size() + 2 * bin.size() + 3 + garbage.size());
  EXPECT_EQ(c.json, 1u);
  EXPECT_EQ(c.binary, 2u);
  EXPECT_EQ(c.unrecognised, 1u);
  EXPECT_EQ(c.decode.messages, 4u);  // 1 JSON + 2 binary + 1 binary before the truncation
  EXPECT_EQ(c.decode.unknown_anchor, 1u);
  EXPECT_EQ(c.decode.malformed, 2u);  // garbage + truncated record
  EXPECT_EQ(c.decode.first_error, "line 2: field 'anchor': unknown anchor 'nope'");
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].epoch.ranges[0].range, 1.5);
  EXPECT_FALSE(got[0].complete);
  expect_same(exact_epoch(), got[1].epoch);
  EXPECT_TRUE(got[1].complete);
  EXPECT_FALSE(got[2].complete);
  expect_same(exact_epoch(), got[3].epoch);

  ingest.stop();
  io.run_for(std::chrono::milliseconds(20));
  EXPECT_EQ(ingest.counters().receive_errors, 0u);
}

TEST(UdpIngest, BadAddressAndCountersFromAnotherThread) {
  asio::io_context io;
  EXPECT_THROW(serve::UdpIngest(io, {.address = "not-an-address"}, wire_site(), [](serve::WireMessage&) {}),
               boost::system::system_error);
  serve::UdpIngest ingest(io, {}, wire_site(), [](serve::WireMessage&) {});
  std::thread runner([&] { io.run_for(std::chrono::milliseconds(300)); });
  udp::socket tx(io, udp::endpoint(udp::v4(), 0));
  std::vector<uint8_t> bin;
  serve::begin_binary(bin);
  serve::append_binary(bin, exact_epoch(), true);
  const udp::endpoint to(asio::ip::make_address("127.0.0.1"), ingest.port());
  for (int i = 0; i < 50; ++i) tx.send_to(asio::buffer(bin), to);
  uint64_t seen = 0;
  for (int i = 0; i < 200 && seen < 50; ++i) {
    seen = ingest.counters().decode.messages;  // read while the io thread writes
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ingest.stop();
  runner.join();
  EXPECT_EQ(ingest.counters().decode.messages, 50u);
}

}  // namespace
}  // namespace rtls::test
