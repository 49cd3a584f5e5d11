// libFuzzer target: the JSON the server writes (fix_json / append_fix_json, alert_json,
// append_json_string, printable) with arbitrary bytes as tag ids, site, instance, anchor ids, alert
// kinds and messages, and arbitrary doubles (NaN, ±inf, huge) as numbers. Invariants:
//   - every output parses with nlohmann::json::parse (strict: invalid UTF-8 is a parse error);
//   - every text field reads back as exactly the input when the input was valid UTF-8, and otherwise
//     as the input with each byte outside a well-formed sequence replaced by U+FFFD (serve/text.hpp);
//   - numbers: a finite coordinate reads back within the printed precision, a non-finite one is null;
//     the same for an alert's since, t and position;
//   - fix_json(f) equals what append_fix_json appends after existing text (which stays untouched);
//   - serve::valid_utf8 agrees with an independent validator; printable() is valid UTF-8 without
//     control characters.
#include <fuzzer/FuzzedDataProvider.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "json_parse.hpp"
#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/live_state.hpp"
#include "rtls/serve/text.hpp"

namespace {

using namespace rtls;
using nlohmann::json;

/// The documented replacement: well-formed sequences kept, every other byte → U+FFFD.
std::string expected_text(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size();) {
    size_t n = 1;
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0xC2 && c <= 0xDF) n = 2;
    if (c >= 0xE0 && c <= 0xEF) n = 3;
    if (c >= 0xF0 && c <= 0xF4) n = 4;
    if (i + n <= s.size() && rtls::fuzz::valid_utf8(s.substr(i, n)) && (c < 0x80 || n > 1)) {
      out.append(s.substr(i, n));
      i += n;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

void check_text(const json& j, std::string_view input) {
  FUZZ_CHECK(j.is_string());
  const std::string& got = j.get_ref<const std::string&>();
  if (rtls::fuzz::valid_utf8(input)) {
    FUZZ_CHECK(got == input);
  } else {
    FUZZ_CHECK(got == expected_text(input));
  }
}

void check_number(const json& j, double v, double precision) {
  if (!std::isfinite(v)) {
    FUZZ_CHECK(j.is_null());
    return;
  }
  FUZZ_CHECK(j.is_number());
  const double got = j.get<double>();
  if (!(std::fabs(got - v) <= precision + std::fabs(v) * 1e-14))
    std::fprintf(stderr, "number %.17g read back as %.17g (%s)\n", v, got, j.dump().c_str());
  FUZZ_CHECK(std::fabs(got - v) <= precision + std::fabs(v) * 1e-14);
}

double any_double(FuzzedDataProvider& in) { return std::bit_cast<double>(in.ConsumeIntegral<uint64_t>()); }

json parse(const std::string& text) { return rtls::fuzz::parse_json_or_abort(text); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  const std::string site = in.ConsumeRandomLengthString(64);
  const std::string instance = in.ConsumeRandomLengthString(64);
  Fix fix;
  fix.tag = in.ConsumeRandomLengthString(300);
  fix.method = method_names().empty()
                   ? fix.method
                   : *method_from_name(
                         method_names()[in.ConsumeIntegralInRange<size_t>(0, method_names().size() - 1)]);
  const bool wild = in.ConsumeBool();  // arbitrary bit patterns, or plain coordinates
  const auto value = [&](double scale) {
    return wild ? any_double(in) : in.ConsumeFloatingPointInRange<double>(-scale, scale);
  };
  fix.t = wild ? any_double(in) : in.ConsumeFloatingPointInRange<double>(0.0, 4e9);
  fix.p = Vec3(value(1e5), value(1e5), value(1e5));
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) fix.cov(r, c) = fix.cov(c, r) = value(100.0);
  fix.flags = in.ConsumeIntegral<uint32_t>();
  fix.n_meas = in.ConsumeIntegral<int>();
  fix.residual = value(100.0);
  const int anchors = in.ConsumeIntegralInRange(0, 4);
  for (int i = 0; i < anchors; ++i) fix.anchors.push_back(in.ConsumeRandomLengthString(32));
  if (in.ConsumeBool()) {  // what NLOS identification says: counts, and links with any bytes as ids
    fix.channel.judged = in.ConsumeIntegral<int>();
    fix.channel.nlos = in.ConsumeIntegral<int>();
    fix.channel.without_diagnostics = in.ConsumeIntegral<int>();
    const int links = in.ConsumeIntegralInRange(0, 4);
    for (int i = 0; i < links; ++i)
      fix.channel.links.push_back(
          {in.ConsumeRandomLengthString(32), in.ConsumeIntegral<uint8_t>(), value(2.0)});
  }
  serve::FixContext context{site, instance, in.ConsumeIntegral<int>(), value(1e4)};

  serve::Alert alert;
  alert.kind = in.ConsumeBool() ? "no_motion" : in.ConsumeRandomLengthString(16);
  alert.tag = fix.tag;
  alert.message = in.ConsumeRandomLengthString(200);
  alert.since = wild ? in.ConsumeFloatingPoint<double>() : in.ConsumeFloatingPointInRange<double>(0.0, 4e9);
  alert.t = wild ? in.ConsumeFloatingPoint<double>() : in.ConsumeFloatingPointInRange<double>(0.0, 4e9);
  alert.p = Vec3(value(1e5), value(1e5), value(1e5));
  alert.floor = in.ConsumeIntegral<int>();
  alert.active = in.ConsumeBool();
  const std::string rest = in.ConsumeRemainingBytesAsString();

  // Fix JSON.
  const std::string text = serve::fix_json(fix, context);
  std::string appended = "[1,";
  serve::append_fix_json(appended, fix, context);
  FUZZ_CHECK(appended.substr(0, 3) == "[1," && appended.substr(3) == text);
  const json j = parse(text);
  FUZZ_CHECK(j.is_object() && j.at("type") == "fix");
  check_text(j.at("site"), site);
  check_text(j.at("instance"), instance);
  check_text(j.at("id"), fix.tag);
  FUZZ_CHECK(j.at("method") == std::string(method_name(fix.method)));
  FUZZ_CHECK(j.at("anchors").is_array() && j.at("anchors").size() == fix.anchors.size());
  for (size_t i = 0; i < fix.anchors.size(); ++i) check_text(j.at("anchors")[i], fix.anchors[i]);
  check_number(j.at("t"), fix.t, 5e-7);
  check_number(j.at("x"), fix.p.x(), 5e-5);
  check_number(j.at("y"), fix.p.y(), 5e-5);
  check_number(j.at("z"), fix.p.z(), 5e-5);
  FUZZ_CHECK(j.at("floor") == context.floor && j.at("n_meas") == fix.n_meas);
  FUZZ_CHECK(j.at("cov").is_array() && j.at("cov").size() == 6);
  for (const auto& c : j.at("cov")) FUZZ_CHECK(c.is_null() || c.is_number());
  FUZZ_CHECK(j.at("flags") == flags_to_string(fix.flags));
  FUZZ_CHECK(j.contains("channel") == !fix.channel.empty());
  if (!fix.channel.empty()) {
    const json& c = j.at("channel");
    FUZZ_CHECK(c.at("judged") == fix.channel.judged && c.at("nlos") == fix.channel.nlos &&
               c.at("without_diagnostics") == fix.channel.without_diagnostics);
    FUZZ_CHECK(c.at("links").is_array() && c.at("links").size() == fix.channel.links.size());
    for (size_t i = 0; i < fix.channel.links.size(); ++i) {
      const json& l = c.at("links")[i];
      check_text(l.at("anchor"), fix.channel.links[i].anchor);
      FUZZ_CHECK(l.at("class") == std::string(link_channel_name(fix.channel.links[i].channel)));
      // Six significant digits; subnormals carry fewer, hence the absolute floor.
      const double p = fix.channel.links[i].p_los;
      check_number(l.at("p_los"), p, std::isfinite(p) ? std::fabs(p) * 1e-5 + 1e-300 : 0.0);
    }
  }
  const json& quality = j.at("quality");
  FUZZ_CHECK(quality.is_number() && quality.get<double>() >= 0.0 && quality.get<double>() <= 1.0);

  // Alert JSON.
  const json a = parse(serve::alert_json(alert, site));
  FUZZ_CHECK(a.is_object() && a.at("type") == "alert" && a.at("active") == alert.active);
  check_text(a.at("site"), site);
  check_text(a.at("kind"), alert.kind);
  check_text(a.at("id"), alert.tag);
  check_text(a.at("message"), alert.message);
  FUZZ_CHECK(a.at("floor") == alert.floor);
  check_number(a.at("since"), alert.since, 5e-4);
  check_number(a.at("t"), alert.t, 5e-4);
  check_number(a.at("x"), alert.p.x(), 5e-4);
  check_number(a.at("y"), alert.p.y(), 5e-4);
  check_number(a.at("z"), alert.p.z(), 5e-4);

  // The string helpers on their own, with the rest of the input.
  std::string literal = "x";
  serve::append_json_string(literal, rest);
  FUZZ_CHECK(literal.front() == 'x');
  check_text(parse(literal.substr(1)), rest);
  FUZZ_CHECK(serve::valid_utf8(rest) == rtls::fuzz::valid_utf8(rest));
  const std::string shown = serve::printable(rest, 64);
  FUZZ_CHECK(rtls::fuzz::valid_utf8(shown));
  for (const char c : shown) FUZZ_CHECK(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f);
  if (rest.size() <= 64 && rtls::fuzz::valid_utf8(rest) && rest.find('\\') == std::string::npos) {
    bool plain = true;
    for (const char c : rest) plain = plain && static_cast<unsigned char>(c) >= 0x20 && c != 0x7f;
    if (plain) FUZZ_CHECK(shown == rest);
  }
  return 0;
}
