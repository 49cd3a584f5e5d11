// Binary ingest: byte layout pinned down, JSON ↔ binary round trips exact, and hostile datagrams
// (truncated at every byte, bad magic, huge counts, NaN, unknown anchor index) counted right without
// losing the records before the damage.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "serve/wire_test_util.hpp"

namespace rtls::test {
namespace {

using serve::DecodeCounts;
using serve::WireMessage;
using serve::WireStatus;

Epoch epoch_number(int k) {
  Epoch e = exact_epoch();
  e.t += k;
  e.tag = "T" + std::to_string(k);
  return e;
}

std::vector<uint8_t> datagram(int n) {
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  for (int k = 0; k < n; ++k) EXPECT_TRUE(serve::append_binary(b, epoch_number(k), k % 2 == 0));
  serve::end_binary(b);
  return b;
}

DecodeCounts decode(std::span<const uint8_t> d, Collected& got) {
  static const AnchorSet site = wire_site();
  DecodeCounts c;
  serve::decode_binary(d, site, Collected::sink, &got, c);
  return c;
}

TEST(WireBinary, ByteLayout) {
  Epoch e;
  e.t = 1.5;
  e.tag = "AB";
  e.ranges = {{3, 2.0, 0.5}};
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  ASSERT_TRUE(serve::append_binary(b, e, true));
  serve::end_binary(b);
  const std::vector<uint8_t> expected = {
      'R', 'T', 'L', 'W', 1, 0,    1,    0,              // magic, version, reserved, 1 record
      0,   0,   0,   0,   0, 0,    0xf8, 0x3f,           // t = 1.5 (f64 LE)
      2,   'A', 'B',                                     // tag
      1,   1,   0,   0,                                  // flags = complete, 1 range, 0 tdoas, 0 aoas
      3,   0,   0,   0,   0, 0x40, 0,    0,    0, 0x3f,  // anchor 3, range 2.0f, sigma 0.5f
  };
  EXPECT_EQ(b, expected);
  EXPECT_TRUE(serve::is_binary_wire(b));
}

TEST(WireBinary, RoundTripThroughJsonAndBinaryIsExact) {
  const AnchorSet site = wire_site();
  const auto d = datagram(5);
  Collected got;
  const auto c = decode(d, got);
  EXPECT_EQ(c.messages, 5u);
  EXPECT_EQ(c.rejected(), 0u) << c.first_error;
  ASSERT_EQ(got.messages.size(), 5u);
  std::vector<uint8_t> again;
  serve::begin_binary(again);
  for (int k = 0; k < 5; ++k) {
    const auto& m = got.messages[static_cast<size_t>(k)];
    EXPECT_EQ(m.complete, k % 2 == 0);
    expect_same(epoch_number(k), m.epoch);
    // binary → JSON → binary gives the same bytes
    WireMessage j;
    std::string err;
    ASSERT_EQ(serve::decode_json_message(serve::encode_json(m.epoch, m.complete, site), site, j, err),
              WireStatus::kOk)
        << err;
    expect_same(m.epoch, j.epoch);
    ASSERT_TRUE(serve::append_binary(again, j.epoch, j.complete));
  }
  EXPECT_EQ(again, d);
}

TEST(WireBinary, TruncatedAtEveryOffsetKeepsTheWholeRecordsBefore) {
  const auto d = datagram(3);
  std::vector<size_t> ends;  // byte offset where each record ends
  {
    std::vector<uint8_t> b;
    serve::begin_binary(b);
    for (int k = 0; k < 3; ++k) {
      serve::append_binary(b, epoch_number(k), k % 2 == 0);
      ends.push_back(b.size());
    }
  }
  ASSERT_EQ(ends.back(), d.size());
  for (size_t n = 0; n < d.size(); ++n) {
    Collected got;
    const auto c = decode(std::span<const uint8_t>(d.data(), n), got);
    size_t whole = 0;
    while (whole < ends.size() && ends[whole] <= n) ++whole;
    EXPECT_EQ(c.messages, whole) << "cut at " << n;
    EXPECT_EQ(c.malformed, 1u) << "cut at " << n;
    EXPECT_EQ(c.rejected(), 1u) << "cut at " << n;
    EXPECT_FALSE(c.first_error.empty());
    for (size_t k = 0; k < got.messages.size(); ++k)
      expect_same(epoch_number(static_cast<int>(k)), got.messages[k].epoch);
  }
}

TEST(WireBinary, BadHeaderTrailingBytesAndFlags) {
  auto d = datagram(2);
  Collected got;
  auto bad_magic = d;
  bad_magic[0] = 'X';
  auto c = decode(bad_magic, got);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_EQ(c.messages, 0u);
  EXPECT_NE(c.first_error.find("bad magic"), std::string::npos);
  auto bad_version = d;
  bad_version[4] = 2;
  EXPECT_EQ(decode(bad_version, got).malformed, 1u);
  auto trailing = d;
  trailing.push_back(0);
  c = decode(trailing, got);
  EXPECT_EQ(c.messages, 2u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_NE(c.first_error.find("1 bytes after the 2 records"), std::string::npos) << c.first_error;
  auto flags = d;
  flags[8 + 8 + 1 + 2] = 0x81;  // the first record's flags byte (tag "T0")
  c = decode(flags, got);
  EXPECT_EQ(c.messages, 1u);
  EXPECT_EQ(c.malformed, 1u);
  EXPECT_NE(c.first_error.find("record 0 at byte 8: field 'flags'"), std::string::npos) << c.first_error;
  const std::vector<uint8_t> big(serve::kMaxDatagram + 1, 0);
  EXPECT_EQ(decode(big, got).too_large, 1u);
}

/// A datagram of: good record, `middle`, good record.
std::vector<uint8_t> sandwich(const Epoch& middle) {
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  serve::append_binary(b, epoch_number(0), true);
  EXPECT_TRUE(serve::append_binary(b, middle, true));
  serve::append_binary(b, epoch_number(2), true);
  return b;
}

TEST(WireBinary, BadRecordsAreSkippedAndCountedByKind) {
  Collected got;
  Epoch nan = epoch_number(1);
  nan.ranges[1].range = std::numeric_limits<double>::quiet_NaN();
  auto c = decode(sandwich(nan), got);
  EXPECT_EQ(c.messages, 2u);
  EXPECT_EQ(c.invalid, 1u);
  EXPECT_NE(c.first_error.find("field 'ranges[1].range'"), std::string::npos) << c.first_error;

  Epoch unknown = epoch_number(1);
  unknown.tdoas[0].anchor_b = 4;  // the site has 4 anchors
  c = decode(sandwich(unknown), got);
  EXPECT_EQ(c.messages, 2u);
  EXPECT_EQ(c.unknown_anchor, 1u);
  EXPECT_NE(c.first_error.find("unknown anchor index 4"), std::string::npos) << c.first_error;

  Epoch huge = epoch_number(1);
  huge.ranges.assign(200, RangeMeas{0, 1.0, 0.0});  // 200 + 2 > kMaxEpochMeasurements, but encodable
  c = decode(sandwich(huge), got);
  EXPECT_EQ(c.messages, 2u);
  EXPECT_EQ(c.invalid, 1u);
  EXPECT_NE(c.first_error.find("too many measurements: 202"), std::string::npos) << c.first_error;

  Epoch untagged = epoch_number(1);
  untagged.tag.clear();
  c = decode(sandwich(untagged), got);
  EXPECT_EQ(c.messages, 2u);
  EXPECT_EQ(c.invalid, 1u);

  // Counts that claim more bytes than the datagram has: truncated, the first record survives.
  auto d = sandwich(epoch_number(1));
  d[8 + 8 + 1 + 2 + 1] = 255;  // first record: 255 ranges
  got.messages.clear();
  c = decode(d, got);
  EXPECT_EQ(c.messages, 0u);
  EXPECT_EQ(c.malformed, 1u);
  d = sandwich(epoch_number(1));
  d[6] = 0xff;  // header announces 65535 records
  d[7] = 0xff;
  c = decode(d, got);
  EXPECT_EQ(c.messages, 3u);
  EXPECT_EQ(c.malformed, 1u);
}

TEST(WireBinary, EncoderRefusesWhatDoesNotFit) {
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  const Epoch e = exact_epoch();
  EXPECT_FALSE(serve::append_binary(b, e, true, 20));
  EXPECT_EQ(b.size(), 8u);
  Epoch long_tag = e;
  long_tag.tag.assign(256, 'x');
  EXPECT_FALSE(serve::append_binary(b, long_tag, true));
  Epoch bad_index = e;
  bad_index.ranges[0].anchor = -1;
  EXPECT_FALSE(serve::append_binary(b, bad_index, true));
  int n = 0;
  while (serve::append_binary(b, e, true)) ++n;
  EXPECT_LE(b.size(), serve::kMaxDatagram);
  Collected got;
  EXPECT_EQ(decode(b, got).messages, static_cast<uint64_t>(n));
}

TEST(WireBinary, DecoderIsAllocationFreeInSteadyState) {
  // The decoder reuses one message; a sink that records the buffers' addresses sees them stable.
  const auto d = datagram(4);
  struct Seen {
    std::vector<const void*> data;
    static void sink(void* c, WireMessage& m) {
      static_cast<Seen*>(c)->data.push_back(m.epoch.ranges.data());
    }
  } seen;
  const AnchorSet site = wire_site();
  DecodeCounts c;
  serve::decode_binary(d, site, Seen::sink, &seen, c);
  serve::decode_binary(d, site, Seen::sink, &seen, c);
  ASSERT_EQ(seen.data.size(), 8u);
  for (size_t i = 1; i < seen.data.size(); ++i) EXPECT_EQ(seen.data[i], seen.data[0]);
}

}  // namespace
}  // namespace rtls::test
