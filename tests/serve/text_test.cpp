// Text from the network on its way into JSON and logs: whatever the bytes, the JSON parses and a
// log excerpt is short and printable.
#include "rtls/serve/text.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/ws_subscription.hpp"

namespace rtls::serve {
namespace {

TEST(Text, Utf8ValidationFollowsTheStandard) {
  EXPECT_TRUE(valid_utf8(""));
  EXPECT_TRUE(valid_utf8("FF1"));
  EXPECT_TRUE(valid_utf8("Feuerwehrmann Müller"));
  EXPECT_TRUE(valid_utf8("\xe2\x82\xac"));      // €
  EXPECT_TRUE(valid_utf8("\xf0\x9f\x9a\x92"));  // 🚒
  EXPECT_FALSE(valid_utf8("T\xff\xfe"));
  EXPECT_FALSE(valid_utf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(valid_utf8("\xe0\x80\xaf"));      // overlong
  EXPECT_FALSE(valid_utf8("\xed\xa0\x80"));      // surrogate
  EXPECT_FALSE(valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_FALSE(valid_utf8("\xe2\x82"));          // cut
  EXPECT_FALSE(valid_utf8("\x80"));
}

TEST(Text, JsonStringsParseWhateverTheBytes) {
  std::string s;
  append_json_string(s, "a\"b\\c\n\x01\x7f");
  EXPECT_EQ(nlohmann::json::parse(s).get<std::string>(), "a\"b\\c\n\x01\x7f");
  s.clear();
  append_json_string(s, "T\xff\xfe ok \xe2\x82\xac");
  EXPECT_EQ(nlohmann::json::parse(s).get<std::string>(), "T\xef\xbf\xbd\xef\xbf\xbd ok \xe2\x82\xac");
  std::mt19937 rng(7);
  for (int k = 0; k < 2000; ++k) {
    std::string bytes(static_cast<size_t>(rng() % 40), '\0');
    for (auto& c : bytes) c = static_cast<char>(rng() & 0xff);
    std::string out;
    append_json_string(out, bytes);
    EXPECT_TRUE(nlohmann::json::accept(out)) << k;
    if (valid_utf8(bytes)) {
      EXPECT_EQ(nlohmann::json::parse(out).get<std::string>(), bytes);
    }
  }
}

TEST(Text, FixJsonOfAHostileTagIsValidJson) {
  Fix f;
  f.tag = std::string("T\xff\xfe\"},{\"x\":1", 13);
  f.p = Vec3(1, 2, 3);
  f.cov = Mat3::Identity();
  f.anchors = {"A\xc0", "B"};
  const std::string j = fix_json(f, {"site\xff", "main", 0, 1.0});
  const auto parsed = nlohmann::json::parse(j);
  EXPECT_EQ(parsed["x"], 1.0);
  EXPECT_EQ(parsed["anchors"].size(), 2u);
}

TEST(Text, ExcerptsAreShortAndPrintable) {
  EXPECT_EQ(printable("abc"), "abc");
  EXPECT_EQ(printable("a\x1b[2Jb"), "a\\x1b[2Jb");
  EXPECT_EQ(printable("T\xff"), "T\\xff");
  EXPECT_EQ(printable("Müller"), "Müller");
  const std::string longer(1 << 20, 'x');
  EXPECT_LE(printable(longer, 64).size(), 64u + 3);
  EXPECT_EQ(printable("\xe2\x82\xac\xe2\x82\xac", 4),
            "\xe2\x82\xac\\xe2…");  // a sequence cut by the limit is escaped
}

TEST(Text, FixedNumbersAreShortAndExact) {
  const auto fixed = [](double v, int decimals) {
    std::string out;
    append_json_fixed(out, v, decimals);
    return out;
  };
  EXPECT_EQ(fixed(1.23456, 3), "1.235");
  EXPECT_EQ(fixed(-0.00004, 4), "-0.0000");
  EXPECT_EQ(fixed(1767225600.123456, 6), "1767225600.123456");
  EXPECT_EQ(fixed(kNaN, 3), "null");
  EXPECT_EQ(fixed(-std::numeric_limits<double>::infinity(), 3), "null");
  // Beyond 1e15 the exponent form, with every digit: short, valid JSON, and read back exactly.
  for (const double v : {1e15, -3.5e200, std::numeric_limits<double>::max(), 123456789012345678.0}) {
    const std::string s = fixed(v, 6);
    EXPECT_LE(s.size(), 24u) << s;
    EXPECT_EQ(nlohmann::json::parse(s).get<double>(), v) << s;
  }
  EXPECT_EQ(fixed(999999999999999.9, 1), "999999999999999.9");
}

TEST(WsSubscription, WhatAClientMaySay) {
  auto p = parse_subscribe(R"({"subscribe": "*"})", 10);
  EXPECT_TRUE(p.ok && p.all);
  p = parse_subscribe(R"({"subscribe": ["A", "B"], "token": "t"})", 10);
  ASSERT_TRUE(p.ok);
  EXPECT_EQ(p.tags, (std::vector<std::string>{"A", "B"}));
  EXPECT_TRUE(p.has_token);
  EXPECT_EQ(p.token, "t");
  for (const char* bad :
       {"", "{", "[]", "42", R"({"subscribe": 42})", R"({"subscribe": [1]})", R"({"subscribe": [""]})",
        R"({"subscribe": "A"})", R"({"subscribe": ["A"], "token": 5})", "{\"subscribe\": [\"\xff\"]}",
        R"({"subscribe": ["A","B","C","D","E","F","G","H","I","J","K"]})"}) {
    p = parse_subscribe(bad, 10);
    EXPECT_FALSE(p.ok) << bad;
    EXPECT_FALSE(p.error.empty()) << bad;
    EXPECT_TRUE(valid_utf8(p.error));
    EXPECT_TRUE(p.tags.empty());
  }
  EXPECT_TRUE(parse_subscribe(R"({"subscribe": [")" + std::string(255, 'x') + R"("]})", 10).ok);
  EXPECT_FALSE(parse_subscribe(R"({"subscribe": [")" + std::string(256, 'x') + R"("]})", 10).ok);
}

}  // namespace
}  // namespace rtls::serve
