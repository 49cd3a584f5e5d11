// Reading a server's fix history back out of its SQLite file (`rtls history export`, docs/server.md
// §Exporting the history): CSV in the fixes format of `rtls solve` plus the history's own columns, or
// GeoJSON points in the site's local frame. The file is opened read-only (SQLite URI mode=ro), so an
// export never takes a write lock on a database a running server is writing; rows are streamed tag by
// tag, one read transaction per tag, so neither the exporter's memory nor the server's WAL grows
// with the size of the history.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "rtls/serve/history.hpp"
#include "rtls/serve/site.hpp"

namespace rtls::serve {

/// A read-only view of a history database written by History (schema version 1).
class HistoryReader {
 public:
  /// HistoryError starting with the path: no such file, not a database, not a history (no `fixes`
  /// table of the expected columns), or a schema newer than this build's.
  explicit HistoryReader(const std::filesystem::path& path);
  ~HistoryReader();
  HistoryReader(const HistoryReader&) = delete;
  HistoryReader& operator=(const HistoryReader&) = delete;

  /// Every tag with at least one stored fix, in byte order of the id.
  std::vector<std::string> tags() const;
  /// Calls `row` for each fix of `tag` with from ≤ t ≤ to, in time order (then insertion order);
  /// returns how many were read. HistoryError if the read fails.
  uint64_t for_each(std::string_view tag, double from, double to,
                    const std::function<void(const StoredFix&)>& row) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class ExportFormat { kCsv, kGeoJson };

struct ExportFilter {
  double from = -std::numeric_limits<double>::infinity();  ///< s, unix time like the stored t
  double to = std::numeric_limits<double>::infinity();
  std::vector<std::string> tags;  ///< empty = every tag
  std::vector<Zone> zones;        ///< keep fixes inside any of them; empty = no zone filter
};

struct ExportSummary {
  uint64_t read = 0;     ///< rows read from the database (after the time and tag filters)
  uint64_t written = 0;  ///< of those, rows written (inside a zone, if any was given)
  size_t tags = 0;       ///< tags with at least one row written
};

/// The CSV header line, without the newline: the fixes format of `rtls solve` (io/fixes_io.hpp)
/// followed by floor, radius, sigma_z, time (ISO 8601 UTC of t) and stored.
std::string_view export_csv_header();

/// Writes the filtered history tag by tag (byte order of the id), each tag in time order. The output
/// is complete and valid even when nothing matched (the header, or an empty FeatureCollection).
ExportSummary export_history(const HistoryReader& reader, const ExportFilter& filter, ExportFormat format,
                             std::ostream& out);

/// A time for --from / --to: seconds since the Unix epoch ("1797573600", "1797573600.25") or ISO
/// 8601 with a UTC designator or offset ("2026-12-18T06:00:00Z", "2026-12-18T07:00:00.5+01:00",
/// "2026-12-18" = midnight UTC). A date-time without Z or offset is refused: local time would
/// silently depend on the machine. std::invalid_argument naming the problem.
double parse_time(std::string_view text);

/// t as ISO 8601 UTC with microseconds ("2026-12-18T06:00:00.250000Z"); "" if t is not finite or
/// outside the years 0000–9999.
std::string format_utc(double t);

}  // namespace rtls::serve
