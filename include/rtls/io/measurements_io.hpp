// Native measurement files (docs/formats.md):
//   ranges  `t,tag,anchor,range[,sigma]`
//   tdoa    `t,tag,idA,idB,ddiff[,sigma]`            ddiff = |p − B| − |p − A| (m)
//   aoa     `t,tag,sensor,azimuth,elevation[,sigma]` rad; azimuth from +X in XY, elevation from +Z
//   heights `t,tag,z[,sigma]`                        m, site frame (a barometer or a known mounting height)
// t in s, lengths in m, sigma = 1σ (0 or absent = the solver's default). Anchor ids are resolved
// against an AnchorSet while reading; an unknown id is a kUnknownAnchor error for that record.
#pragma once

#include <filesystem>
#include <ostream>
#include <span>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/records.hpp"

namespace rtls::io {

std::vector<MeasRecord> read_ranges(CsvReader& reader, const AnchorSet& anchors);
std::vector<MeasRecord> read_ranges(const std::filesystem::path& path, const AnchorSet& anchors,
                                    Diagnostics& diag);

/// default_tag empty: the tag column is required. Otherwise a file without a tag column is read
/// with this tag (the UTIL logs are single-tag and have none).
std::vector<MeasRecord> read_tdoas(CsvReader& reader, const AnchorSet& anchors,
                                   std::string_view default_tag = {});
std::vector<MeasRecord> read_tdoas(const std::filesystem::path& path, const AnchorSet& anchors,
                                   Diagnostics& diag);

std::vector<MeasRecord> read_aoas(CsvReader& reader, const AnchorSet& anchors);
std::vector<MeasRecord> read_aoas(const std::filesystem::path& path, const AnchorSet& anchors,
                                  Diagnostics& diag);

std::vector<MeasRecord> read_heights(CsvReader& reader);

/// Streaming forms of the readers above: every accepted record goes to `sink` as soon as its line
/// is read, so that memory does not grow with the file.
void read_ranges(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink);
void read_tdoas(CsvReader& reader, const AnchorSet& anchors, std::string_view default_tag,
                const RecordSink& sink);
void read_aoas(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink);
void read_heights(CsvReader& reader, const RecordSink& sink);

/// Each writer writes the records of its kind (others are ignored) with round-trip precision;
/// anchor indices are written as the ids of `anchors`.
void write_ranges(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors);
void write_tdoas(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors);
void write_aoas(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors);
void write_heights(std::ostream& out, std::span<const MeasRecord> records);

}  // namespace rtls::io
