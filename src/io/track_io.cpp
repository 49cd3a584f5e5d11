#include "rtls/io/track_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

namespace rtls::io {

std::vector<eval::TrackPoint> read_track(CsvReader& reader, const TrackColumns& columns) {
  const int c_t = reader.require(columns.t);
  const int c_x = reader.require(columns.x);
  const int c_y = reader.require(columns.y);
  const int c_z = reader.header().find(columns.z);
  const int c_tag = reader.header().find(columns.tag);
  // A fixes file's covariance (cxx … czz) and flags, where present: rtls eval scores consistency.
  static constexpr std::array<const char*, 6> kCov{"cxx", "cxy", "cxz", "cyy", "cyz", "czz"};
  std::array<int, 6> c_cov{};
  bool has_cov = true;
  for (size_t i = 0; i < kCov.size(); ++i) {
    c_cov[i] = reader.header().find(kCov[i]);
    has_cov = has_cov && c_cov[i] >= 0;
  }
  const int c_flags = reader.header().find("flags");
  std::array<int, 4> c_q{-1, -1, -1, -1};
  if (columns.lever) {
    static constexpr std::array<const char*, 4> kQ{"qx", "qy", "qz", "qw"};
    for (size_t i = 0; i < kQ.size(); ++i) c_q[i] = reader.require(kQ[i]);
  }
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
    if (columns.lever) {
      const Eigen::Quaterniond q(row.number(c_q[3], "qw"), row.number(c_q[0], "qx"), row.number(c_q[1], "qy"),
                                 row.number(c_q[2], "qz"));
      if (row.ok() && std::abs(q.norm() - 1.0) > 0.01)
        row.fail(IssueKind::kInvalidValue, fmt::format("quaternion not of unit norm: |q| = {}", q.norm()));
      if (row.ok()) p.p += q.normalized() * *columns.lever;
    }
    if (has_cov) {
      std::array<double, 6> c{};
      for (size_t i = 0; i < c.size(); ++i)
        c[i] = row.has(c_cov[i]) ? row.any_number(c_cov[i], kCov[i]) : kNaN;
      p.cov << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
    }
    if (const std::string_view f = row.text_or(c_flags, ""); !f.empty()) {
      const auto bits = flags_from_string(f);
      if (bits)
        p.flags = *bits;
      else
        row.fail(IssueKind::kMalformed, fmt::format("unknown flag in 'flags': {}", excerpt(f)));
    }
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
