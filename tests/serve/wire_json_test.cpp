// JSON-lines ingest: the documented message forms decode to exact values, encode_json reads back
// bit for bit, and every kind of bad line is rejected with its line and field while the rest survive.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "serve/wire_test_util.hpp"

namespace rtls::test {
namespace {

using serve::WireMessage;
using serve::WireStatus;

WireStatus decode(std::string_view line, WireMessage& m, std::string& error) {
  static const AnchorSet site = wire_site();
  return serve::decode_json_message(line, site, m, error);
}

TEST(WireJson, SingleMeasurementsOfEachKind) {
  WireMessage m;
  std::string err;
  ASSERT_EQ(decode(R"({"t":1.5,"tag":"T1","type":"range","anchor":"A2","range":4.2,"sigma":0.05})", m, err),
            WireStatus::kOk)
      << err;
  EXPECT_FALSE(m.complete);
  EXPECT_EQ(m.epoch.t, 1.5);
  EXPECT_EQ(m.epoch.tag, "T1");
  ASSERT_EQ(m.epoch.ranges.size(), 1u);
  EXPECT_EQ(m.epoch.ranges[0].anchor, 1);
  EXPECT_EQ(m.epoch.ranges[0].range, 4.2);
  EXPECT_EQ(m.epoch.ranges[0].sigma, 0.05);
  EXPECT_EQ(m.epoch.ranges[0].weight, 1.0);
  EXPECT_TRUE(std::isnan(m.epoch.ranges[0].quality));

  ASSERT_EQ(decode(R"({"t":2,"tag":5,"type":"tdoa","a":"A1","b":7,"ddiff":-0.3,"weight":0.5,"quality":0.9})",
                   m, err),
            WireStatus::kOk)
      << err;
  EXPECT_EQ(m.epoch.tag, "5");  // integer ids are their decimal text
  ASSERT_EQ(m.epoch.tdoas.size(), 1u);
  EXPECT_TRUE(m.epoch.ranges.empty());  // the reused message was cleared
  EXPECT_EQ(m.epoch.tdoas[0].anchor_a, 0);
  EXPECT_EQ(m.epoch.tdoas[0].anchor_b, 3);
  EXPECT_EQ(m.epoch.tdoas[0].ddiff, -0.3);
  EXPECT_EQ(m.epoch.tdoas[0].weight, 0.5);
  EXPECT_EQ(m.epoch.tdoas[0].quality, 0.9);

  ASSERT_EQ(decode(R"({"t":3,"tag":"T1","type":"aoa","sensor":"A3","azimuth":-2.5,"elevation":1.2})", m, err),
            WireStatus::kOk)
      << err;
  ASSERT_EQ(m.epoch.aoas.size(), 1u);
  EXPECT_EQ(m.epoch.aoas[0].sensor, 2);
  EXPECT_EQ(m.epoch.aoas[0].azimuth, -2.5);
  EXPECT_EQ(m.epoch.aoas[0].elevation, 1.2);
  EXPECT_EQ(m.epoch.aoas[0].sigma, 0.0);
}

TEST(WireJson, WholeEpochIsComplete) {
  WireMessage m;
  std::string err;
  ASSERT_EQ(
      decode(
          R"({"t":10,"tag":"FF2","ranges":[{"anchor":"A1","range":1},{"anchor":"A3","range":2,"sigma":0.1}],
                       "tdoas":[{"a":"A1","b":"A2","ddiff":0.25}],"aoas":[]})",
          m, err),
      WireStatus::kOk)
      << err;
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(m.epoch.count(), 3);
  EXPECT_EQ(m.epoch.ranges[1].anchor, 2);
  EXPECT_EQ(m.epoch.ranges[1].sigma, 0.1);
  EXPECT_EQ(m.epoch.tdoas[0].anchor_b, 1);
  ASSERT_EQ(decode(R"({"t":10,"tag":"FF2","ranges":[{"anchor":"A1","range":1}],"complete":false})", m, err),
            WireStatus::kOk);
  EXPECT_FALSE(m.complete);
}

TEST(WireJson, EncodeReadsBackExactly) {
  const AnchorSet site = wire_site();
  Epoch e = exact_epoch();
  e.t = 0.1 + 0.2;  // not a short decimal: needs the round-trip digits
  e.ranges[0].range = 1.0 / 3.0;
  e.ranges[1].weight = 0.7;
  e.tdoas[0].quality = 0.123456789012345;
  for (const bool complete : {true, false}) {
    WireMessage m;
    std::string err;
    ASSERT_EQ(serve::decode_json_message(serve::encode_json(e, complete, site), site, m, err),
              WireStatus::kOk)
        << err;
    EXPECT_EQ(m.complete, complete);
    expect_same(e, m.epoch);
    EXPECT_EQ(m.epoch.ranges[1].weight, 0.7);
    EXPECT_EQ(m.epoch.tdoas[0].quality, 0.123456789012345);
  }
  Epoch one;
  one.t = 4;
  one.tag = "T";
  one.tdoas = {{1, 0, 0.5, 0.0}};
  const std::string line = serve::encode_json(one, false, site);
  EXPECT_NE(line.find(R"("type":"tdoa")"), std::string::npos) << line;
  WireMessage m;
  std::string err;
  ASSERT_EQ(serve::decode_json_message(line, site, m, err), WireStatus::kOk) << err;
  EXPECT_FALSE(m.complete);
  expect_same(one, m.epoch);
}

struct BadCase {
  const char* line;
  WireStatus status;
  const char* error_part;
};

TEST(WireJson, BadMessagesNameTheField) {
  const BadCase cases[] = {
      {R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":"x"})", WireStatus::kMalformed,
       "field 'range'"},
      {R"({"t":1,"tag":"T","type":"range","anchor":"A9","range":1})", WireStatus::kUnknownAnchor, "'A9'"},
      {R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":1,"sigma":-0.1})", WireStatus::kInvalidValue,
       "field 'sigma'"},
      {R"({"t":1,"tag":"","type":"range","anchor":"A1","range":1})", WireStatus::kInvalidValue,
       "field 'tag'"},
      {R"({"t":1e999,"tag":"T","type":"range","anchor":"A1","range":1})", WireStatus::kInvalidValue,
       "number overflow parsing '1e999'"},
      {R"({"t":1,"tag":"T","type":"range","anchor":"A1"})", WireStatus::kMalformed, "field 'range': missing"},
      {R"({"t":1,"tag":"T","type":"tdoa","a":"A1","b":"A1","ddiff":0})", WireStatus::kInvalidValue,
       "field 'b'"},
      {R"({"t":1,"tag":"T","type":"aoa","sensor":"A1","azimuth":0,"elevation":4})", WireStatus::kInvalidValue,
       "field 'elevation'"},
      {R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":-3.5})", WireStatus::kInvalidValue,
       "field 'range': -3.5 m is not a distance"},
      {R"({"t":1,"tag":"T","ranges":[{"anchor":"A1","range":2},{"anchor":"A2","range":-1.01}]})",
       WireStatus::kInvalidValue, "field 'ranges[1].range'"},
      {R"({"t":1,"tag":"T","type":"blink"})", WireStatus::kMalformed, "field 'type'"},
      {R"({"t":1,"tag":"T"})", WireStatus::kMalformed, "field 'type': missing"},
      {R"({"t":1,"tag":"T","ranges":[{"anchor":"A1","range":1},{"anchor":"A2","range":1,"weight":0}]})",
       WireStatus::kInvalidValue, "field 'ranges[1].weight'"},
      {R"({"t":1,"tag":"T","ranges":[{"anchor":"A1","range":1},{"anchor":"B","range":1}]})",
       WireStatus::kUnknownAnchor, "field 'ranges[1].anchor'"},
      {R"({"t":1,"tag":"T","ranges":[3]})", WireStatus::kMalformed, "field 'ranges[0]'"},
      {R"({"t":1,"tag":"T","ranges":{}})", WireStatus::kMalformed, "field 'ranges': expected an array"},
      {R"({"t":1,"tag":"T","ranges":[{"anchor":"A1","range":1} )", WireStatus::kMalformed, "invalid JSON"},
      {R"([1,2])", WireStatus::kMalformed, "expected a JSON object"},
  };
  for (const auto& c : cases) {
    WireMessage m;
    std::string err;
    EXPECT_EQ(decode(c.line, m, err), c.status) << c.line << " → " << err;
    EXPECT_NE(err.find(c.error_part), std::string::npos) << c.line << " → " << err;
  }
}

TEST(WireJson, ASlightlyNegativeRangeIsABiasedShortRangeAndIsTaken) {
  WireMessage m;
  std::string err;
  EXPECT_EQ(decode(R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":-0.08})", m, err),
            WireStatus::kOk)
      << err;
  ASSERT_EQ(m.epoch.ranges.size(), 1u);
  EXPECT_DOUBLE_EQ(m.epoch.ranges[0].range, -0.08);
  EXPECT_EQ(decode(R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":-1})", m, err), WireStatus::kOk)
      << err;
}

TEST(WireJson, SizeAndCountLimits) {
  std::string many = R"({"t":1,"tag":"T","ranges":[)";
  for (int i = 0; i <= serve::kMaxEpochMeasurements; ++i)
    many += std::string(i ? "," : "") + R"({"anchor":"A1","range":1})";
  many += "]}";
  WireMessage m;
  std::string err;
  EXPECT_EQ(decode(many, m, err), WireStatus::kInvalidValue);
  EXPECT_NE(err.find(fmt::format("too many measurements: {}", serve::kMaxEpochMeasurements + 1)),
            std::string::npos)
      << err;
  const std::string huge = R"({"t":1,"tag":")" + std::string(serve::kMaxJsonLine, 'x') + R"("})";
  EXPECT_EQ(decode(huge, m, err), WireStatus::kTooLarge);
}

TEST(WireJson, LinesCountRejectionsAndKeepTheRest) {
  const AnchorSet site = wire_site();
  const std::string text =
      "{\"t\":1,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"A1\",\"range\":1}\r\n"
      "\n"
      "  \t\n"
      "{\"t\":2,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"Q\",\"range\":1}\n"
      "not json\n"
      "{\"t\":3,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"A1\",\"range\":1,\"sigma\":-1}\n"
      "{\"t\":4,\"tag\":\"T\",\"type\":\"range\",\"anchor\":\"A2\",\"range\":2}";  // no final newline
  Collected got;
  serve::DecodeCounts counts;
  serve::decode_json_lines(text, site, Collected::sink, &got, counts);
  ASSERT_EQ(got.messages.size(), 2u);
  EXPECT_EQ(got.messages[0].epoch.t, 1.0);
  EXPECT_EQ(got.messages[1].epoch.t, 4.0);
  EXPECT_EQ(counts.messages, 2u);
  EXPECT_EQ(counts.unknown_anchor, 1u);
  EXPECT_EQ(counts.malformed, 1u);
  EXPECT_EQ(counts.invalid, 1u);
  EXPECT_EQ(counts.rejected(), 3u);
  EXPECT_EQ(counts.first_error, "line 4: field 'anchor': unknown anchor 'Q'");
  EXPECT_STREQ(serve::wire_status_name(WireStatus::kUnknownAnchor), "unknown anchor");
}

}  // namespace
}  // namespace rtls::test
