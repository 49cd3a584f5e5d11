// Inter-anchor range files: `idA,idB,range[,sigma][,t]` (metres, seconds). The same pair may appear
// many times (repeated measurements), in either order.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <vector>

#include "rtls/core/inter_anchor.hpp"
#include "rtls/io/csv.hpp"

namespace rtls::io {

/// Reads the rows. idA == idB, a negative range or a non-positive sigma is kInvalidValue; NaN/inf is
/// kNonFinite; an id containing ';' is kInvalidValue. Bad rows are reported and skipped.
std::vector<InterAnchorRange> read_inter_anchor(CsvReader& reader);
std::vector<InterAnchorRange> read_inter_anchor(const std::filesystem::path& path, Diagnostics& diag);

/// Writes `t,idA,idB,range,sigma` with round-trip precision (sigma 0 is written as an empty field).
void write_inter_anchor(std::ostream& out, std::span<const InterAnchorRange> ranges);

}  // namespace rtls::io
