// Heights on the live ingest: the JSON forms (single "type":"height" and the "heights" array of an
// epoch) decode to exact values and read back bit for bit; bad heights are refused naming the field;
// the binary format (version 1: ranges, TDOAs, AoAs) refuses an epoch with a height instead of
// dropping it.
#include <gtest/gtest.h>

#include <cmath>

#include "serve/wire_test_util.hpp"

namespace rtls::test {
namespace {

using serve::WireMessage;
using serve::WireStatus;

TEST(WireHeight, SingleAndEpochFormsDecodeAndReadBack) {
  const AnchorSet site = wire_site();
  WireMessage m;
  std::string err;
  ASSERT_EQ(
      serve::decode_json_message(R"({"t":4,"tag":"T1","type":"height","z":1.25,"sigma":0.3})", site, m, err),
      WireStatus::kOk)
      << err;
  EXPECT_FALSE(m.complete);
  ASSERT_EQ(m.epoch.heights.size(), 1u);
  EXPECT_EQ(m.epoch.heights[0].z, 1.25);
  EXPECT_EQ(m.epoch.heights[0].sigma, 0.3);
  EXPECT_EQ(m.epoch.count(), 1);

  const std::string line =
      R"({"t":5,"tag":"T1","ranges":[{"anchor":"A1","range":3.5}],"heights":[{"z":-0.5,"weight":0.25}]})";
  ASSERT_EQ(serve::decode_json_message(line, site, m, err), WireStatus::kOk) << err;
  EXPECT_TRUE(m.complete);
  ASSERT_EQ(m.epoch.heights.size(), 1u);
  EXPECT_EQ(m.epoch.heights[0].z, -0.5);
  EXPECT_EQ(m.epoch.heights[0].weight, 0.25);
  ASSERT_EQ(m.epoch.ranges.size(), 1u);

  WireMessage again;
  ASSERT_EQ(serve::decode_json_message(serve::encode_json(m.epoch, true, site), site, again, err),
            WireStatus::kOk)
      << err;
  EXPECT_EQ(again.epoch.heights.size(), 1u);
  EXPECT_EQ(again.epoch.heights[0].z, -0.5);
  EXPECT_EQ(again.epoch.heights[0].weight, 0.25);
  Epoch one;
  one.t = 6;
  one.tag = "T2";
  one.heights.push_back({.z = 2.75, .sigma = 0.5});
  const std::string single = serve::encode_json(one, false, site);
  EXPECT_NE(single.find(R"("type":"height")"), std::string::npos) << single;
  ASSERT_EQ(serve::decode_json_message(single, site, again, err), WireStatus::kOk) << err;
  EXPECT_EQ(again.epoch.heights[0].z, 2.75);
}

TEST(WireHeight, BadHeightsAreRefusedNamingTheField) {
  const AnchorSet site = wire_site();
  WireMessage m;
  std::string err;
  EXPECT_EQ(serve::decode_json_message(R"({"t":4,"tag":"T1","type":"height"})", site, m, err),
            WireStatus::kMalformed);
  EXPECT_EQ(err, "field 'z': missing");
  EXPECT_EQ(serve::decode_json_message(R"({"t":4,"tag":"T1","type":"height","z":"up"})", site, m, err),
            WireStatus::kMalformed);
  EXPECT_EQ(err, "field 'z': expected a number, got string");
  EXPECT_EQ(serve::decode_json_message(R"({"t":4,"tag":"T1","heights":[{"z":1,"sigma":-2}]})", site, m, err),
            WireStatus::kInvalidValue);
  EXPECT_EQ(err, "field 'heights[0].sigma': sigma must be finite and >= 0, got -2");
  EXPECT_EQ(serve::decode_json_message(R"({"t":4,"tag":"T1","heights":{"z":1}})", site, m, err),
            WireStatus::kMalformed);
  EXPECT_EQ(err, "field 'heights': expected an array, got object");
  EXPECT_EQ(serve::decode_json_message(R"({"t":4,"tag":"T1","type":"altitude","z":1})", site, m, err),
            WireStatus::kMalformed);
  EXPECT_EQ(err, "field 'type': 'altitude' is not range, tdoa, aoa or height");
}

TEST(WireHeight, BinaryVersionOneRefusesAnEpochWithAHeight) {
  Epoch e = exact_epoch();
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  ASSERT_TRUE(serve::append_binary(b, e, true));
  const size_t before = b.size();
  e.heights.push_back({.z = 1.0});
  EXPECT_FALSE(serve::append_binary(b, e, true));
  EXPECT_EQ(b.size(), before);  // nothing appended
}

}  // namespace
}  // namespace rtls::test
