// Receive diagnostics on the ingest wire (docs/formats.md §Ingest): the `diag` array of JSON lines
// and the diagnostics block of a binary record round trip exactly, absent registers stay absent, and
// NaN, out-of-range registers, unknown or repeated anchors and truncated blocks are rejected with
// the field named, without losing the messages around them.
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

LinkDiagnostics dw1000(int anchor) {
  LinkDiagnostics d;
  d.anchor = anchor;
  d.fp_index = 47744;
  d.fp_ampl1 = 9472;
  d.fp_ampl2 = 11264;
  d.fp_ampl3 = 8192;
  d.cir_power = 3584;
  d.std_noise = 48;
  d.max_noise = 1344;
  d.rxpacc = 1016;
  return d;
}

LinkDiagnostics lps(int anchor) {  // what a Crazyflie tag logs: only SNR and the power difference
  LinkDiagnostics d;
  d.anchor = anchor;
  d.snr = 42.5;
  d.power_dif = -1.25;
  return d;
}

Epoch with_diagnostics() {
  Epoch e = exact_epoch();
  e.diagnostics = {dw1000(0), lps(2), dw1000(3)};
  return e;
}

void expect_same_diagnostics(const Epoch& a, const Epoch& b) {
  ASSERT_EQ(a.diagnostics.size(), b.diagnostics.size());
  for (size_t i = 0; i < a.diagnostics.size(); ++i) {
    EXPECT_EQ(a.diagnostics[i].anchor, b.diagnostics[i].anchor);
    for (const LinkDiagnosticsField& f : kLinkDiagnosticsFieldTable) {
      const double x = a.diagnostics[i].*f.member, y = b.diagnostics[i].*f.member;
      EXPECT_TRUE(x == y || (std::isnan(x) && std::isnan(y))) << f.name << ": " << x << " vs " << y;
    }
  }
}

DecodeCounts decode_json(const std::string& text, Collected& got) {
  static const AnchorSet site = wire_site();
  DecodeCounts c;
  serve::decode_json_lines(text, site, Collected::sink, &got, c);
  return c;
}

DecodeCounts decode_binary(std::span<const uint8_t> d, Collected& got) {
  static const AnchorSet site = wire_site();
  DecodeCounts c;
  serve::decode_binary(d, site, Collected::sink, &got, c);
  return c;
}

TEST(WireDiagnostics, JsonRoundTripKeepsEveryRegisterAndLeavesAbsentOnesOut) {
  const AnchorSet site = wire_site();
  const Epoch e = with_diagnostics();
  const std::string line = serve::encode_json(e, true, site);
  EXPECT_NE(line.find(R"("diag":[{"anchor":"A1")"), std::string::npos) << line;
  EXPECT_EQ(line.find("null"), std::string::npos) << "absent registers are left out: " << line;
  Collected got;
  const DecodeCounts c = decode_json(line, got);
  ASSERT_EQ(c.messages, 1u) << c.first_error;
  expect_same(e, got.messages[0].epoch);
  expect_same_diagnostics(e, got.messages[0].epoch);
}

TEST(WireDiagnostics, ASingleMeasurementCarriesTheDiagnosticsOfItsLinkAndNullIsAbsent) {
  Collected got;
  const DecodeCounts c = decode_json(R"({"t":1,"tag":"T","type":"range","anchor":"A2","range":4.2,)"
                                     R"("diag":[{"anchor":"A2","fp_ampl1":9000,"rxpacc":1000,"snr":null}]})",
                                     got);
  ASSERT_EQ(c.messages, 1u) << c.first_error;
  const Epoch& e = got.messages[0].epoch;
  ASSERT_EQ(e.diagnostics.size(), 1u);
  EXPECT_EQ(e.diagnostics[0].anchor, 1);
  EXPECT_EQ(e.diagnostics[0].fp_ampl1, 9000.0);
  EXPECT_EQ(e.diagnostics[0].rxpacc, 1000.0);
  EXPECT_TRUE(std::isnan(e.diagnostics[0].snr));
  EXPECT_TRUE(std::isnan(e.diagnostics[0].cir_power));
  ASSERT_NE(e.diagnostics_of(1), nullptr);
  EXPECT_EQ(e.diagnostics_of(0), nullptr);
}

TEST(WireDiagnostics, BadJsonDiagnosticsAreRejectedByNameAndTheNextLineStillCounts) {
  const std::string good = R"({"t":1,"tag":"T","type":"range","anchor":"A1","range":4})";
  struct Case {
    const char* diag;
    WireStatus status;
    const char* error;
  };
  const Case cases[] = {
      {R"("diag":{"anchor":"A1"})", WireStatus::kMalformed, "field 'diag': expected an array"},
      {R"("diag":[3])", WireStatus::kMalformed, "field 'diag[0]': expected an object"},
      {R"("diag":[{"fp_ampl1":1}])", WireStatus::kMalformed, "field 'diag[0].anchor': missing"},
      {R"("diag":[{"anchor":"B7"}])", WireStatus::kUnknownAnchor, "field 'diag[0].anchor': unknown anchor"},
      {R"("diag":[{"anchor":"A1","cir_power":"high"}])", WireStatus::kMalformed,
       "field 'diag[0].cir_power': expected a number"},
      {R"("diag":[{"anchor":"A1","fp_ampl2":-3}])", WireStatus::kInvalidValue,
       "field 'diag[0].fp_ampl2': -3 is out of range (must be finite and >= 0)"},
      {R"("diag":[{"anchor":"A1","rxpacc":0}])", WireStatus::kInvalidValue,
       "field 'diag[0].rxpacc': 0 is out of range (must be finite and > 0)"},
      {R"("diag":[{"anchor":"A1"},{"anchor":"A1"}])", WireStatus::kInvalidValue,
       "field 'diag[1].anchor': a second record for the anchor of diag[0]"},
      {R"("diag":[{"anchor":"A1","snr":1e999}])", WireStatus::kInvalidValue, "number overflow"},
  };
  for (const Case& k : cases) {
    std::string bad = good;
    bad.insert(bad.size() - 1, std::string(",") + k.diag);
    Collected got;
    const DecodeCounts c = decode_json(bad + "\n" + good + "\n", got);
    EXPECT_EQ(c.messages, 1u) << k.diag;
    EXPECT_EQ(c.rejected(), 1u) << k.diag;
    EXPECT_EQ(k.status == WireStatus::kMalformed       ? c.malformed
              : k.status == WireStatus::kUnknownAnchor ? c.unknown_anchor
                                                       : c.invalid,
              1u)
        << k.diag << ": " << c.first_error;
    EXPECT_NE(c.first_error.find(k.error), std::string::npos) << c.first_error;
    EXPECT_EQ(c.first_error.rfind("line 1: ", 0), 0u) << c.first_error;
  }
}

TEST(WireDiagnostics, BinaryBlockLayoutAndRoundTrip) {
  Epoch one;
  one.t = 1.5;
  one.tag = "AB";
  one.ranges = {{3, 2.0, 0.5}};
  LinkDiagnostics d;
  d.anchor = 3;
  d.fp_ampl1 = 2.0;  // field 1
  d.rxpacc = 0.5;    // field 7
  one.diagnostics = {d};
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  ASSERT_TRUE(serve::append_binary(b, one, true));
  ASSERT_EQ(b.size(), 8u + 25u + 13u);  // header, the version-1 record, the block
  EXPECT_EQ(b[8 + 8 + 3], 0x03) << "flags: complete | diagnostics";
  const std::vector<uint8_t> block(b.begin() + 33, b.end());
  const std::vector<uint8_t> expected = {
      1,                 // one link
      3,    0,           // anchor index 3
      0x82, 0,           // registers present: bit 1 (fp_ampl1) and bit 7 (rxpacc)
      0,    0, 0, 0x40,  // 2.0f
      0,    0, 0, 0x3f,  // 0.5f
  };
  EXPECT_EQ(block, expected);

  std::vector<uint8_t> many;
  serve::begin_binary(many);
  Epoch e = with_diagnostics();
  ASSERT_TRUE(serve::append_binary(many, e, true));
  e.diagnostics.clear();  // a record without a block next to one with it
  ASSERT_TRUE(serve::append_binary(many, e, false));
  Collected got;
  const DecodeCounts c = decode_binary(many, got);
  ASSERT_EQ(c.messages, 2u) << c.first_error;
  expect_same(with_diagnostics(), got.messages[0].epoch);
  expect_same_diagnostics(with_diagnostics(), got.messages[0].epoch);
  EXPECT_TRUE(got.messages[1].epoch.diagnostics.empty());
}

std::vector<uint8_t> one_record(const Epoch& e) {
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  EXPECT_TRUE(serve::append_binary(b, e, true));
  return b;
}

TEST(WireDiagnostics, BinaryNanUnknownBitsAndUnknownAnchorsAreNamed) {
  Epoch e;
  e.t = 2.0;
  e.tag = "T";
  e.ranges = {{1, 3.0, 0.0}};
  e.diagnostics = {dw1000(1)};
  const std::vector<uint8_t> good = one_record(e);
  const size_t head = good.size() - 4 * 8 - 4;  // anchor u16, mask u16, then 8 registers
  ASSERT_EQ(good[head - 1], 1u);                // the link count

  {  // a register sent as NaN
    std::vector<uint8_t> b = good;
    const uint32_t nan = std::bit_cast<uint32_t>(std::numeric_limits<float>::quiet_NaN());
    std::memcpy(&b[head + 4 + 4], &nan, 4);  // the second register present: fp_ampl1
    Collected got;
    const DecodeCounts c = decode_binary(b, got);
    EXPECT_EQ(c.invalid, 1u);
    EXPECT_NE(c.first_error.find("field 'diag[0].fp_ampl1': NaN"), std::string::npos) << c.first_error;
  }
  {  // a negative amplitude
    std::vector<uint8_t> b = good;
    const uint32_t neg = std::bit_cast<uint32_t>(-5.0f);
    std::memcpy(&b[head + 4 + 8], &neg, 4);  // fp_ampl2
    Collected got;
    const DecodeCounts c = decode_binary(b, got);
    EXPECT_EQ(c.invalid, 1u);
    EXPECT_NE(c.first_error.find("field 'diag[0].fp_ampl2': -5 is out of range"), std::string::npos)
        << c.first_error;
  }
  {  // mask bits beyond the ten registers
    std::vector<uint8_t> b = good;
    b[head + 3] |= 0x80;
    b.insert(b.end(), 4, 0);  // the register that bit would announce, so the length still adds up
    Collected got;
    const DecodeCounts c = decode_binary(b, got);
    EXPECT_EQ(c.malformed, 1u);
    EXPECT_NE(c.first_error.find("unknown register bits"), std::string::npos) << c.first_error;
  }
  {  // an anchor index the site does not have
    std::vector<uint8_t> b = good;
    b[head] = 9;
    Collected got;
    const DecodeCounts c = decode_binary(b, got);
    EXPECT_EQ(c.unknown_anchor, 1u);
    EXPECT_NE(c.first_error.find("field 'diag[0]': unknown anchor index 9"), std::string::npos)
        << c.first_error;
  }
}

TEST(WireDiagnostics, ABinaryBlockTruncatedAnywhereLosesOnlyItsRecord) {
  Epoch first;
  first.t = 1.0;
  first.tag = "OK";
  first.ranges = {{0, 2.0, 0.0}};
  std::vector<uint8_t> b;
  serve::begin_binary(b);
  ASSERT_TRUE(serve::append_binary(b, first, true));
  const size_t first_end = b.size();
  ASSERT_TRUE(serve::append_binary(b, with_diagnostics(), true));
  for (size_t cut = first_end + 1; cut < b.size(); ++cut) {
    Collected got;
    const DecodeCounts c = decode_binary(std::span(b.data(), cut), got);
    ASSERT_EQ(c.messages, 1u) << "cut at " << cut;
    EXPECT_EQ(got.messages[0].epoch.tag, "OK");
    EXPECT_EQ(c.malformed, 1u) << "cut at " << cut;
    EXPECT_NE(c.first_error.find("truncated"), std::string::npos) << c.first_error;
  }
  Collected got;
  EXPECT_EQ(decode_binary(b, got).messages, 2u);
}

}  // namespace
}  // namespace rtls::test
