#include "rtls/io/track_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>

namespace rtls::io {

std::vector<eval::TrackPoint> read_track(CsvReader& reader, const TrackColumns& columns) {
  const int c_t = reader.require(columns.t);
  const int c_x = reader.require(columns.x);
  const int c_y = reader.require(columns.y);
  const int c_z = reader.header().find(columns.z);
  const int c_tag = reader.header().find(columns.tag);
  std::vector<eval::TrackPoint> out;
  TimeOrder order;
  while (reader.next()) {
    RowParser row(reader);
    eval::TrackPoint p;
    p.t = row.number(c_t, columns.t);
    p.p.x() = row.number(c_x, columns.x);
    p.p.y() = row.number(c_y, columns.y);
    p.p.z() = row.has(c_z) ? row.any_number(c_z, columns.z) : kNaN;
    if (row.ok() && std::isinf(p.p.z()))
      row.fail(IssueKind::kNonFinite, fmt::format("'{}' is not finite: {}", columns.z, p.p.z()));
    p.tag = std::string(row.text_or(c_tag, ""));
    row.check_time(order, p.tag, p.t);
    if (!row.accept()) continue;
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<eval::TrackPoint> read_track(const std::filesystem::path& path, Diagnostics& diag,
                                         const TrackColumns& columns) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_track(reader, columns);
}

void write_track(std::ostream& out, std::span<const eval::TrackPoint> points) {
  const bool tagged = std::any_of(points.begin(), points.end(), [](const auto& p) { return !p.tag.empty(); });
  out << (tagged ? "t,tag,x,y,z\n" : "t,x,y,z\n");
  for (const auto& p : points) {
    if (tagged)
      fmt::print(out, "{},{},{},{},{}\n", p.t, p.tag, p.p.x(), p.p.y(), p.p.z());
    else
      fmt::print(out, "{},{},{},{}\n", p.t, p.p.x(), p.p.y(), p.p.z());
  }
}

}  // namespace rtls::io
