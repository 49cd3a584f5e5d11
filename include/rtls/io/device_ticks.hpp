// Raw device timestamps in CSV fields: a non-negative decimal integer of DW1000 ticks that fits the
// 40-bit register (0 … 2^40 − 1). Anything else is reported on the row: not an integer → malformed,
// too large → invalid value.
#pragma once

#include <cstdint>
#include <string_view>

#include "rtls/io/csv.hpp"

namespace rtls::io {

/// Required tick field (0 on failure; the row is then marked failed).
uint64_t read_ticks(RowParser& row, const CsvReader& reader, int col, std::string_view name);
/// Required non-negative integer (sequence numbers), at most max_value.
uint64_t read_unsigned(RowParser& row, const CsvReader& reader, int col, std::string_view name,
                       uint64_t max_value);

}  // namespace rtls::io
