// The times of `rtls history export`: Unix seconds or ISO 8601 in, ISO 8601 UTC out. The stored t is
// the measurement time as the sources give it, which the server treats as Unix time.
#include <fmt/format.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "rtls/serve/history_export.hpp"

namespace rtls::serve {
namespace {

constexpr const char* kExpected = "expected seconds or ISO 8601 UTC like 2026-12-18T06:00:00Z";

[[noreturn]] void bad(std::string_view text, const std::string& why) {
  throw std::invalid_argument(fmt::format("'{}': {} ({})", text, why, kExpected));
}

// Reads exactly `n` digits at `pos`, or fails naming `what`.
int digits(std::string_view text, size_t& pos, size_t n, const char* what) {
  int v = 0;
  for (size_t i = 0; i < n; ++i, ++pos) {
    if (pos >= text.size() || text[pos] < '0' || text[pos] > '9') bad(text, fmt::format("bad {}", what));
    v = 10 * v + (text[pos] - '0');
  }
  return v;
}

void expect(std::string_view text, size_t& pos, char c, const char* what) {
  if (pos >= text.size() || text[pos] != c) bad(text, fmt::format("expected '{}' {}", c, what));
  ++pos;
}

void in_range(std::string_view text, int v, int lo, int hi, const char* what) {
  if (v < lo || v > hi) bad(text, fmt::format("{} {} is out of range {}–{}", what, v, lo, hi));
}

}  // namespace

double parse_time(std::string_view text) {
  if (text.empty()) bad(text, "empty time");
  double seconds = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), seconds);
  // "2026-12-18" would read as 2026: only a number that is the whole text is seconds.
  if (ec == std::errc() && end == text.data() + text.size()) {
    if (!std::isfinite(seconds)) bad(text, "not a finite time");
    return seconds;
  }
  size_t pos = 0;
  const int year = digits(text, pos, 4, "year");
  expect(text, pos, '-', "after the year");
  const int month = digits(text, pos, 2, "month");
  expect(text, pos, '-', "after the month");
  const int day = digits(text, pos, 2, "day");
  in_range(text, month, 1, 12, "month");
  using namespace std::chrono;
  const year_month_day date{std::chrono::year(year), std::chrono::month(static_cast<unsigned>(month)),
                            std::chrono::day(static_cast<unsigned>(day))};
  if (!date.ok()) bad(text, fmt::format("{:04}-{:02} has no day {}", year, month, day));
  const auto whole_days = static_cast<int64_t>(sys_days(date).time_since_epoch().count());
  if (pos == text.size()) return static_cast<double>(whole_days * 86400);

  if (text[pos] != 'T' && text[pos] != 't') bad(text, "expected 'T' between the date and the time");
  ++pos;
  const int hour = digits(text, pos, 2, "hour");
  expect(text, pos, ':', "after the hour");
  const int minute = digits(text, pos, 2, "minute");
  int second = 0;
  if (pos < text.size() && text[pos] == ':') {
    ++pos;
    second = digits(text, pos, 2, "second");
  }
  in_range(text, hour, 0, 23, "hour");
  in_range(text, minute, 0, 59, "minute");
  if (second == 60) bad(text, "a leap second has no Unix time");
  in_range(text, second, 0, 59, "second");
  double fraction = 0.0;
  if (pos < text.size() && (text[pos] == '.' || text[pos] == ',')) {
    const size_t start = pos++;
    while (pos < text.size() && text[pos] >= '0' && text[pos] <= '9') ++pos;
    if (pos == start + 1) bad(text, "no digits after the decimal sign");
    const std::string digits_text = "0." + std::string(text.substr(start + 1, pos - start - 1));
    std::from_chars(digits_text.data(), digits_text.data() + digits_text.size(), fraction);
  }
  int offset = 0;  // s east of UTC
  if (pos < text.size() && (text[pos] == 'Z' || text[pos] == 'z')) {
    ++pos;
  } else if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) {
    const int sign = text[pos++] == '-' ? -1 : 1;
    const int oh = digits(text, pos, 2, "offset hours");
    if (pos < text.size() && text[pos] == ':') ++pos;
    const int om = digits(text, pos, 2, "offset minutes");
    in_range(text, oh, 0, 23, "offset hours");
    in_range(text, om, 0, 59, "offset minutes");
    offset = sign * (oh * 3600 + om * 60);
  } else {
    bad(text, pos == text.size() ? "no time zone: add Z for UTC (local time would depend on the machine)"
                                 : "unexpected text after the time");
  }
  if (pos != text.size()) bad(text, "unexpected text after the time zone");
  const int64_t whole = whole_days * 86400 + hour * 3600 + minute * 60 + second - offset;
  // One rounding only: the whole seconds are exact in a double, the sum rounds once.
  return static_cast<double>(whole) + fraction;
}

std::string format_utc(double t) {
  constexpr double kFirst = -62167219200.0;  // 0000-01-01T00:00:00Z
  constexpr double kEnd = 253402300800.0;    // 10000-01-01T00:00:00Z
  if (!std::isfinite(t)) return {};
  double whole = std::floor(t);
  auto micros = static_cast<int64_t>(std::llround((t - whole) * 1e6));
  if (micros == 1000000) {
    whole += 1.0;
    micros = 0;
  }
  if (whole < kFirst || whole >= kEnd) return {};
  const auto secs = static_cast<int64_t>(whole);
  const int64_t day_count = secs >= 0 ? secs / 86400 : -((-secs + 86399) / 86400);
  const int64_t rest = secs - day_count * 86400;
  using namespace std::chrono;
  const year_month_day date{sys_days(std::chrono::days(day_count))};
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:06}Z", static_cast<int>(date.year()),
                     static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()), rest / 3600,
                     rest / 60 % 60, rest % 60, micros);
}

}  // namespace rtls::serve
