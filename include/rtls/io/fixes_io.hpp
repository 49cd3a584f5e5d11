// Fix files, the output of `rtls solve`:
//   t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags,iterations,anchors
// covariance in m² (upper triangle), method by name (core/fix.hpp), flags as names joined by '|'
// (empty = clean fix), anchors = ids of the anchors used joined by ';'. Numbers are written with
// the shortest representation that reads back to the same double.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <string_view>
#include <vector>

#include "rtls/core/fix.hpp"
#include "rtls/io/csv.hpp"

namespace rtls::io {

/// The header line, without the newline.
std::string_view fixes_header();

/// For streaming output: the header once, then one row per fix.
void write_fixes_header(std::ostream& out);
void write_fix(std::ostream& out, const Fix& fix);
/// Header + all rows.
void write_fixes(std::ostream& out, std::span<const Fix> fixes);

/// Required columns: t, tag, x, y, z, method; the others default (cov / residual NaN, counts 0,
/// no flags, no anchors). cov and residual may be NaN; n_meas and iterations must be integers; an
/// unknown method or flag name is a kMalformed error.
std::vector<Fix> read_fixes(CsvReader& reader);
std::vector<Fix> read_fixes(const std::filesystem::path& path, Diagnostics& diag);

}  // namespace rtls::io
