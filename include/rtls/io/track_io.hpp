// Position tracks: truth files and estimate files, `t,x,y,z` with an optional `tag` column.
// Extra columns are ignored, so the UTIL `<stem>.gt.csv` (t,x,y,z,qx,...), the Bielefeld
// `<name>.vicon.csv` and fix files (rtls solve output) all read as tracks directly.
#pragma once

#include <filesystem>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "rtls/eval/track.hpp"
#include "rtls/io/csv.hpp"

namespace rtls::io {

/// Column names to read; e.g. {.x = "ekf_x", .y = "ekf_y"} reads one track of the Bielefeld
/// author estimates (which have no z: a missing z column gives 2-D points, z = NaN).
struct TrackColumns {
  std::string t = "t";
  std::string x = "x";
  std::string y = "y";
  std::string z = "z";
  std::string tag = "tag";
  /// A body-frame offset (m) of the point a truth file should give, e.g. a tag's antenna on a vehicle
  /// whose body origin the motion capture tracks: each position becomes p + R(q)·lever, with the unit
  /// quaternion of columns qx, qy, qz, qw (then required).
  std::optional<Vec3> lever = std::nullopt;
};

/// t, x, y required and finite; z may be absent, empty or "nan" (2-D point) but not ±inf; tag
/// optional (absent = ""). Time must not go backwards per tag.
std::vector<eval::TrackPoint> read_track(CsvReader& reader, const TrackColumns& columns = {});
std::vector<eval::TrackPoint> read_track(const std::filesystem::path& path, Diagnostics& diag,
                                         const TrackColumns& columns = {});

/// Writes `t,tag,x,y,z` (or `t,x,y,z` when no point has a tag) with round-trip precision.
void write_track(std::ostream& out, std::span<const eval::TrackPoint> points);

}  // namespace rtls::io
