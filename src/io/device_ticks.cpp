#include "rtls/io/device_ticks.hpp"

#include <fmt/format.h>

#include <charconv>

#include "rtls/ranging/dw1000_time.hpp"

namespace rtls::io {

uint64_t read_unsigned(RowParser& row, const CsvReader& reader, int col, std::string_view name,
                       uint64_t max_value) {
  if (!row.ok() || col < 0) return 0;  // a row with the wrong field count has already failed
  const std::string_view field = reader.fields()[static_cast<size_t>(col)];
  if (field.empty()) {
    row.fail(IssueKind::kMalformed, fmt::format("empty field '{}'", name));
    return 0;
  }
  uint64_t value = 0;
  const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec == std::errc::result_out_of_range) {
    row.fail(IssueKind::kInvalidValue,
             fmt::format("'{}' = {} is out of range (max {})", name, excerpt(field), max_value));
    return 0;
  }
  if (ec != std::errc() || ptr != field.data() + field.size()) {
    row.fail(IssueKind::kMalformed,
             fmt::format("'{}' is not a non-negative integer: '{}'", name, excerpt(field)));
    return 0;
  }
  if (value > max_value) {
    row.fail(IssueKind::kInvalidValue,
             fmt::format("'{}' = {} is out of range (max {})", name, value, max_value));
    return 0;
  }
  return value;
}

uint64_t read_ticks(RowParser& row, const CsvReader& reader, int col, std::string_view name) {
  return read_unsigned(row, reader, col, name, ranging::kDwMask);
}

}  // namespace rtls::io
