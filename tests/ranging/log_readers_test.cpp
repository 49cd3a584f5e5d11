// The raw TWR log and raw arrival log readers (io layer): good rows, wrap-around, and every kind of
// malformed record with its file:line diagnostic.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <iostream>
#include <random>
#include <sstream>

#include "rtls/core/constants.hpp"
#include "rtls/io/arrival_log_io.hpp"
#include "rtls/io/twr_log_io.hpp"
#include "rtls/ranging/dw1000_time.hpp"
#include "rtls/ranging/twr_exchange.hpp"

namespace rtls::io {
namespace {

using ranging::AntennaDelays;
using ranging::TwrMethod;

AnchorSet anchors() {
  return AnchorSet(
      {{"A0", Vec3(0, 0, 2), 250e-9}, {"A1", Vec3(6, 0, 2), 260e-9}, {"A2", Vec3(0, 6, 2), 255e-9}});
}

std::string row(double t, const char* tag, const char* anchor, const ranging::TwrTimestamps& s,
                const char* method) {
  return fmt::format("{},{},{},{},{},{},{},{},{},{}\n", t, tag, anchor, s.poll_tx, s.poll_rx, s.resp_tx,
                     s.resp_rx, s.final_tx, s.final_rx, method);
}

constexpr const char* kHeader = "t,tag,anchor,poll_tx,poll_rx,resp_tx,resp_rx,final_tx,final_rx,method\n";

TEST(TwrLogReader, ConvertsExchangesIntoRangesWithBothAntennaDelays) {
  const AnchorSet set = anchors();
  const AntennaDelays tag = AntennaDelays::symmetric(245e-9);
  std::mt19937_64 rng(5);
  std::string text = std::string("# simulated\n") + kHeader;
  const double dist[3] = {3.0, 4.5, 7.25};
  for (int k = 0; k < 3; ++k) {
    ranging::ExchangeConfig c;
    c.method = TwrMethod::kAltDs;
    c.distance = dist[k];
    c.reply_a = 800e-6;
    c.reply_b = 400e-6;
    // A's counter wraps during the exchange for k = 1.
    const ranging::TwrDevice a{{k == 1 ? ranging::kDwMask - 20000 : 1000u, 12e-6}, tag};
    const ranging::TwrDevice b{{77777u, -9e-6}, AntennaDelays::symmetric(set[k].antenna_delay)};
    const auto ts = ranging::simulate_exchange(c, a, b, 0.0, rng);
    const char* method = k == 2 ? "ss" : (k == 0 ? "" : "sds");
    text += row(0.1 * k, "T", set[k].id.c_str(), ts, method);
  }
  std::istringstream in(text);
  Diagnostics diag;
  CsvReader reader(in, "twr.csv", diag);
  TwrLogOptions o;
  o.tag_delays = tag;
  const auto recs = read_twr_log(reader, set, o);
  EXPECT_TRUE(diag.empty()) << diag.summary() << (diag.issues().empty() ? "" : diag.issues()[0].str());
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_NEAR(recs[0].range()->range, 3.0, 0.01);  // default method altds
  // SDS keeps ¼(e_A − e_B)(reply_b − reply_a) = ¼·21 ppm·(−400 µs) = −2.1 ns.
  EXPECT_NEAR(recs[1].range()->range, 4.5 - 0.25 * 21e-6 * 400e-6 * kSpeedOfLightVacuum, 0.01);
  EXPECT_EQ(recs[2].range()->anchor, 2);
  // SS keeps ½(e_A − e_B)·reply_b = ½·21 ppm·400 µs = 4.2 ns = 1.26 m.
  EXPECT_NEAR(recs[2].range()->range, 7.25 + 0.5 * 21e-6 * 400e-6 * kSpeedOfLightVacuum, 0.01);
  EXPECT_EQ(recs[1].line, 4);
}

TEST(TwrLogReader, MalformedRecordsAreReportedWithFileAndLine) {
  const std::string text = std::string(kHeader) +
                           "0.1,T,A0,100,200,300,400,500,600,altds\n"       // 2: fine (short, drift-free)
                           "0.2,T,A0,100,200,30x,400,500,600,\n"            // 3: not an integer
                           "0.3,T,A0,100,200,300,1099511627776,500,600,\n"  // 4: > 2^40 − 1
                           "0.4,T,A0,100,200,300,400,500,600,ds\n"          // 5: unknown method
                           "0.5,T,A9,100,200,300,400,500,600,\n"            // 6: unknown anchor
                           "0.6,T,A0,400,200,300,100,500,600,\n"            // 7: negative round
                           "0.7,T,A0,100,200,300\n"                         // 8: field count
                           "0.05,T,A0,100,200,300,400,500,600,\n"           // 9: time backwards
                           "0.8,T,A0,100,200,300,400,,,ss\n"                // 10: SS needs no final: fine
                           "0.9,T,A0,100,200,300,400,,,sds\n";              // 11: DS without final
  std::istringstream in(text);
  Diagnostics diag;
  CsvReader reader(in, "bad.csv", diag);
  const AnchorSet set({{"A0", Vec3(0, 0, 0), 0.0}});
  const auto recs = read_twr_log(reader, set, {});
  EXPECT_EQ(recs.size(), 2u);
  ASSERT_EQ(diag.issues().size(), 8u) << diag.summary();
  const auto has = [&](int line, IssueKind kind, const std::string& part) {
    for (const auto& i : diag.issues())
      if (i.line == line && i.kind == kind && i.str().find(part) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(has(3, IssueKind::kMalformed, "bad.csv:3: malformed: 'resp_tx' is not a non-negative integer"));
  EXPECT_TRUE(has(4, IssueKind::kInvalidValue, "out of range"));
  EXPECT_TRUE(has(5, IssueKind::kMalformed, "unknown TWR method 'ds'"));
  EXPECT_TRUE(has(6, IssueKind::kUnknownAnchor, "A9"));
  EXPECT_TRUE(has(7, IssueKind::kInvalidValue, "negative interval"));
  EXPECT_TRUE(has(8, IssueKind::kMalformed, "expected 10 fields"));
  EXPECT_TRUE(has(9, IssueKind::kTimeBackwards, "t = 0.05"));
  EXPECT_TRUE(has(11, IssueKind::kMalformed, "empty field 'final_tx'"));
  EXPECT_EQ(diag.errors(), 8);
}

TEST(TwrLogReader, DsLogWithoutFinalColumnsIsAnErrorPerRowAndStrictModeThrows) {
  const std::string text = "t,tag,anchor,poll_tx,poll_rx,resp_tx,resp_rx\n0.1,T,A0,1,2,3,4\n";
  const AnchorSet set({{"A0", Vec3(0, 0, 0), 0.0}});
  {
    std::istringstream in(text);
    Diagnostics diag;
    CsvReader reader(in, "f.csv", diag);
    EXPECT_TRUE(read_twr_log(reader, set, {}).empty());
    ASSERT_EQ(diag.issues().size(), 1u);
    EXPECT_NE(diag.issues()[0].message.find("needs final_tx and final_rx"), std::string::npos);
  }
  std::istringstream in(text);
  Diagnostics strict(Policy::kStrict);
  CsvReader reader(in, "f.csv", strict);
  EXPECT_THROW(read_twr_log(reader, set, {}), ReadError);
}

TEST(ArrivalLogReader, ReadsBlinksAndSyncsAndReportsBadRows) {
  const std::string text =
      "kind,anchor,source,seq,rx,tx\n"
      "sync,A1,A0,0,1000,2000\n"  // 2
      "blink,A0,tagX,5,3000,\n"   // 3
      "blink,A1,tagY,5,3001,\n"   // 4
      "blink,A2,tagX,5,3002,\n"   // 5
      "ping,A1,tagX,5,3001,\n"    // 6: unknown kind
      "sync,A1,A7,1,1000,2000\n"  // 7: unknown source
      "sync,A1,A0,1,1000,\n"      // 8: sync without tx
      "blink,A1,tagX,-1,3001,\n"  // 9: negative seq
      "sync,A0,A0,2,10,20\n"      // 10: own sync
      "blink,A3,tagX,5,3001,\n";  // 11: unknown anchor
  std::istringstream in(text);
  Diagnostics diag;
  CsvReader reader(in, "arr.csv", diag);
  const ArrivalLog log = read_arrival_log(reader, anchors());
  ASSERT_EQ(log.events.size(), 4u);
  EXPECT_EQ(log.tags, (std::vector<std::string>{"tagX", "tagY"}));
  EXPECT_EQ(log.events[0].kind, ranging::RawArrival::Kind::kSync);
  EXPECT_EQ(log.events[0].source, 0);
  EXPECT_EQ(log.events[0].tx, 2000u);
  EXPECT_EQ(log.events[3].source, 0);  // tagX
  EXPECT_EQ(log.events[2].source, 1);  // tagY
  EXPECT_EQ(log.lines[3], 5);
  EXPECT_EQ(diag.errors(), 6) << diag.summary();
  EXPECT_EQ(diag.count(IssueKind::kMalformed), 3);  // kind, empty tx, negative seq
  EXPECT_EQ(diag.count(IssueKind::kUnknownAnchor), 2);
  EXPECT_EQ(diag.count(IssueKind::kInvalidValue), 1);
  EXPECT_EQ(diag.issues()[0].str(), "arr.csv:6: malformed: unknown kind 'ping' (blink, sync)");
}

}  // namespace
}  // namespace rtls::io
