// `rtls loadgen` through the real binary: argument errors, and a bounded send to a UDP socket the test
// opens, whose datagrams decode to exactly what the summary says was sent.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <nlohmann/json.hpp>

#include "cli/cli_support.hpp"
#include "rtls/serve/wire.hpp"

namespace rtls::test {
namespace {

const char* kAnchors = "id,x,y,z\nA1,0,0,2.5\nA2,12,0,2.5\nA3,12,9,2.5\nA4,0,9,2.5\nA5,6,4.5,3\n";

/// A UDP socket on 127.0.0.1 with an ephemeral port.
class UdpReceiver {
 public:
  UdpReceiver() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    const int size = 4 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &size, sizeof size);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }
  ~UdpReceiver() { ::close(fd_); }
  int port() const { return port_; }
  /// Every datagram already queued (non-blocking).
  std::vector<std::vector<uint8_t>> drain() {
    std::vector<std::vector<uint8_t>> out;
    std::array<uint8_t, 65536> buf{};
    for (;;) {
      const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT);
      if (n < 0) break;
      out.emplace_back(buf.begin(), buf.begin() + n);
    }
    return out;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

TEST(LoadgenCli, RefusesNonLoopbackAndBadInput) {
  const auto anchors = write_file("loadgen_anchors.csv", kAnchors);
  const auto remote = run_rtls("loadgen --target 10.1.2.3:9000 --anchors " + anchors.string(), "lg-remote");
  EXPECT_NE(remote.exit_code, 0);
  EXPECT_NE(remote.err.find("not a loopback address"), std::string::npos) << remote.err;
  const auto http = run_rtls(
      "loadgen --target 127.0.0.1:9000 --http 192.168.0.1:80 --anchors " + anchors.string(), "lg-http");
  EXPECT_NE(http.err.find("--http: 192.168.0.1 is not a loopback address"), std::string::npos) << http.err;
  const auto name = run_rtls("loadgen --target example.com:9000 --anchors " + anchors.string(), "lg-name");
  EXPECT_NE(name.err.find("not a numeric address"), std::string::npos) << name.err;
  const auto port = run_rtls("loadgen --target 127.0.0.1:99999 --anchors " + anchors.string(), "lg-port");
  EXPECT_NE(port.err.find("bad port"), std::string::npos) << port.err;
  const auto missing =
      run_rtls("loadgen --target 127.0.0.1:9000 --anchors /nonexistent/anchors.csv", "lg-missing");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
  const auto bad = write_file("loadgen_bad_anchors.csv", "id,x,y\nA1,0,0\n");
  const auto cols = run_rtls("loadgen --target 127.0.0.1:9000 --anchors " + bad.string(), "lg-cols");
  EXPECT_NE(cols.exit_code, 0);
  EXPECT_NE(cols.err.find("missing column"), std::string::npos) << cols.err;
  const auto fmt =
      run_rtls("loadgen --target 127.0.0.1:9000 --format xml --anchors " + anchors.string(), "lg-fmt");
  EXPECT_NE(fmt.err.find("--format must be binary or json"), std::string::npos) << fmt.err;
}

nlohmann::json send(UdpReceiver& rx, const std::string& args, const std::string& name) {
  const auto anchors = write_file("loadgen_anchors.csv", kAnchors);
  const auto r = run_rtls(
      fmt::format("loadgen --target 127.0.0.1:{} --anchors {} {}", rx.port(), anchors.string(), args), name);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(r.out);
}

struct Counter {
  uint64_t epochs = 0, measurements = 0;
  std::vector<std::string> tags;
  std::vector<Epoch> epochs_seen;
  static void sink(void* c, serve::WireMessage& m) {
    auto* self = static_cast<Counter*>(c);
    self->epochs_seen.push_back(m.epoch);
    ++self->epochs;
    self->measurements += static_cast<uint64_t>(m.epoch.count());
    self->tags.push_back(m.epoch.tag);
  }
};

TEST(LoadgenCli, BinaryBatchesArriveAndDecode) {
  UdpReceiver rx;
  const auto s = send(rx, "--tags 3 --rate 2000 --max-epochs 40 --batch 4 --format binary", "lg-binary");
  EXPECT_EQ(s["sent_epochs"], 40);
  EXPECT_EQ(s["sent_measurements"], 200);  // 5 ranges per epoch
  EXPECT_EQ(s["datagrams"], 10);
  EXPECT_EQ(s["send_errors"], 0);
  const auto got = rx.drain();
  ASSERT_EQ(got.size(), 10u);
  const AnchorSet site({{"A1", Vec3(0, 0, 2.5)},
                        {"A2", Vec3(12, 0, 2.5)},
                        {"A3", Vec3(12, 9, 2.5)},
                        {"A4", Vec3(0, 9, 2.5)},
                        {"A5", Vec3(6, 4.5, 3)}});
  Counter c;
  serve::DecodeCounts counts;
  for (const auto& d : got) serve::decode_binary(d, site, Counter::sink, &c, counts);
  EXPECT_EQ(counts.rejected(), 0u) << counts.first_error;
  EXPECT_EQ(c.epochs, 40u);
  EXPECT_EQ(c.measurements, 200u);
  EXPECT_EQ(c.tags[0], "LG0");
  EXPECT_EQ(c.tags[4], "LG1");  // round robin over 3 tags
  // The ranges of an epoch come from one position (σ 0.05 m): |r_i − r_j| ≤ |a_i − a_j| + 0.5 m, and
  // no range is longer than the anchors' diagonal (the tags stay inside their box).
  for (const auto& e : c.epochs_seen)
    for (const auto& ri : e.ranges) {
      EXPECT_LT(ri.range, (site.position(0) - site.position(2)).norm() + 0.5);
      for (const auto& rj : e.ranges)
        EXPECT_LE(std::abs(ri.range - rj.range),
                  (site.position(ri.anchor) - site.position(rj.anchor)).norm() + 0.5);
    }
}

TEST(LoadgenCli, JsonTdoaLinesArriveAndDecode) {
  UdpReceiver rx;
  const auto s =
      send(rx, "--tags 2 --rate 5000 --max-epochs 9 --batch 3 --format json --measurement tdoa --seed 3",
           "lg-json");
  EXPECT_EQ(s["sent_epochs"], 9);
  EXPECT_EQ(s["sent_measurements"], 36);  // 4 differences against A1
  const auto got = rx.drain();
  ASSERT_EQ(got.size(), 3u);
  const AnchorSet site({{"A1", Vec3(0, 0, 2.5)},
                        {"A2", Vec3(12, 0, 2.5)},
                        {"A3", Vec3(12, 9, 2.5)},
                        {"A4", Vec3(0, 9, 2.5)},
                        {"A5", Vec3(6, 4.5, 3)}});
  Counter c;
  serve::DecodeCounts counts;
  for (const auto& d : got)
    serve::decode_json_lines({reinterpret_cast<const char*>(d.data()), d.size()}, site, Counter::sink, &c,
                             counts);
  EXPECT_EQ(counts.rejected(), 0u) << counts.first_error;
  EXPECT_EQ(c.epochs, 9u);
  EXPECT_EQ(c.measurements, 36u);
  // Without --http there is no server section; with an --http nobody listens on, the error is reported.
  EXPECT_FALSE(s.contains("server"));
  const auto h = send(rx, "--max-epochs 2 --http 127.0.0.1:1 --settle 0", "lg-nohttp");
  EXPECT_TRUE(h["server"].contains("error_after")) << h.dump();
}

}  // namespace
}  // namespace rtls::test
