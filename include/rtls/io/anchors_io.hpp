// Anchor files: `id,x,y,z[,delay]` (metres; delay = antenna delay in seconds, default 0). AoA
// location sensors are anchors too and live in the same file.
#pragma once

#include <filesystem>
#include <ostream>

#include "rtls/core/anchor.hpp"
#include "rtls/io/csv.hpp"

namespace rtls::io {

/// Reads the rows of an anchor file. A repeated id is a kDuplicateId error (the first definition
/// stays); an id containing ';' is a kInvalidValue error (';' separates ids in fix files).
AnchorSet read_anchors(CsvReader& reader);
AnchorSet read_anchors(const std::filesystem::path& path, Diagnostics& diag);

/// Writes `id,x,y,z,delay` with round-trip precision.
void write_anchors(std::ostream& out, const AnchorSet& anchors);

}  // namespace rtls::io
