// Measurement file formats by name, detection from the header, and the importers for the two real
// datasets in ../shared/data:
//   util-tdoa      UTIL `<stem>.tdoa.csv` = `t,idA,idB,ddiff`, no tag column (tag "0")
//   bielefeld-twr  wide `t,tag,d0,d1,d2,d3`: one row = one ranging round, column dk = range to
//                  anchor "k"; an empty dk field means "not measured in this round"
// Their anchor files (`id,x,y,z`) and truth files (`t,x,y,z,...`) are native-compatible.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string_view>
#include <vector>

#include "rtls/core/anchor.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/records.hpp"

namespace rtls::io {

enum class Format : uint8_t { kRanges, kTdoa, kAoa, kUtilTdoa, kBielefeldTwr, kHeights };

/// "ranges", "tdoa", "aoa", "util-tdoa", "bielefeld-twr", "heights".
std::string_view format_name(Format f);
std::optional<Format> format_from_name(std::string_view name);
std::vector<std::string_view> format_names();

/// Format implied by the header's column names, std::nullopt if none fits. A tdoa header without
/// a tag column is util-tdoa; `t` plus columns d<k> is bielefeld-twr; `t,tag,z` without x or y (a
/// track) is heights.
std::optional<Format> detect_format(const CsvHeader& header);

/// Wide TWR rows → one range record per dk column (all with the row's t and tag, so that the
/// default epoch grouping makes one epoch per row). The tag column is optional (default "0"). A dk
/// column whose anchor k is not in the set is reported once (kUnknownAnchor, at the header line)
/// and ignored. Any problem in a row skips the whole row.
std::vector<MeasRecord> read_bielefeld_twr(CsvReader& reader, const AnchorSet& anchors);
void read_bielefeld_twr(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink);

/// Reads any measurement format; format std::nullopt = detect from the header (kUnknownFormat,
/// fatal, if that fails).
std::vector<MeasRecord> read_measurements(CsvReader& reader, const AnchorSet& anchors,
                                          std::optional<Format> format = std::nullopt);
std::vector<MeasRecord> read_measurements(const std::filesystem::path& path, const AnchorSet& anchors,
                                          Diagnostics& diag, std::optional<Format> format = std::nullopt);
/// Streaming: every record goes to `sink` as it is read (memory independent of the file's size).
void read_measurements(CsvReader& reader, const AnchorSet& anchors, std::optional<Format> format,
                       const RecordSink& sink);
void read_measurements(const std::filesystem::path& path, const AnchorSet& anchors, Diagnostics& diag,
                       std::optional<Format> format, const RecordSink& sink);

/// The companion files of a dataset measurement file, derived from its name:
///   util-tdoa      dir/<stem>.tdoa.csv    → dir/anchors.csv, dir/<stem>.gt.csv
///   bielefeld-twr  dir/<name>.ranges.csv  → dir/anchors.csv, dir/<name>.vicon.csv
/// Native formats: dir/anchors.csv and no truth. Paths are not checked for existence.
struct DatasetFiles {
  std::filesystem::path anchors;
  std::filesystem::path measurements;
  std::filesystem::path truth;  ///< empty if the format has no convention for it
};
DatasetFiles dataset_files(const std::filesystem::path& measurements, Format format);

}  // namespace rtls::io
