#include "rtls/io/measurements_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

namespace rtls::io {
namespace {

int resolve(RowParser& row, const AnchorSet& anchors, std::string_view id) {
  if (!row.ok()) return -1;
  if (const auto index = anchors.find(id)) return *index;
  row.fail(IssueKind::kUnknownAnchor, fmt::format("unknown anchor '{}'", excerpt(id)));
  return -1;
}

double read_sigma(RowParser& row, int col) {
  const double sigma = row.number_or(col, "sigma", 0.0);
  if (row.ok() && sigma < 0.0) row.fail(IssueKind::kInvalidValue, fmt::format("negative sigma {}", sigma));
  return sigma;
}

/// Reads the common leading fields; the tag column may be absent when default_tag is given.
struct Common {
  int c_t = -1;
  int c_tag = -1;
  int c_sigma = -1;
  std::string default_tag;

  Common(const CsvReader& reader, std::string_view fallback_tag) : default_tag(fallback_tag) {
    c_t = reader.require("t");
    c_tag = default_tag.empty() ? reader.require("tag") : reader.header().find("tag");
    c_sigma = reader.header().find("sigma");
  }
  MeasRecord start(RowParser& row, const CsvReader& reader) const {
    MeasRecord r;
    r.t = row.number(c_t, "t");
    r.tag = std::string(c_tag >= 0 ? row.text(c_tag, "tag") : std::string_view(default_tag));
    r.line = reader.line();
    return r;
  }
};

const std::string& id_of(const AnchorSet& anchors, int index) {
  static const std::string kInvalid = "?";
  return index >= 0 && index < anchors.size() ? anchors[index].id : kInvalid;
}

}  // namespace

namespace {

// The loop every measurement reader shares: the common columns, then `parse` reads the record's own
// fields, then the per-tag time order; a row is kept only if nothing in it failed.
template <typename Parse>
void read_rows(CsvReader& reader, const Common& common, Parse parse, const RecordSink& sink) {
  TimeOrder order;
  while (reader.next()) {
    RowParser row(reader);
    MeasRecord r = common.start(row, reader);
    const auto m = parse(row);
    row.check_time(order, r.tag, r.t);
    if (!row.accept()) continue;
    r.meas = m;
    sink(std::move(r));
  }
}

RecordSink push_to(std::vector<MeasRecord>& out) {
  return [&out](MeasRecord&& r) { out.push_back(std::move(r)); };
}

}  // namespace

void read_ranges(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink) {
  const Common common(reader, {});
  const int c_anchor = reader.require("anchor");
  const int c_range = reader.require("range");
  return read_rows(
      reader, common,
      [&](RowParser& row) {
        RangeMeas m;
        const std::string_view id = row.text(c_anchor, "anchor");
        m.range = row.number(c_range, "range");
        m.sigma = read_sigma(row, common.c_sigma);
        m.anchor = resolve(row, anchors, id);
        return m;
      },
      sink);
}

void read_tdoas(CsvReader& reader, const AnchorSet& anchors, std::string_view default_tag,
                const RecordSink& sink) {
  const Common common(reader, default_tag);
  const int c_a = reader.require("idA");
  const int c_b = reader.require("idB");
  const int c_d = reader.require("ddiff");
  return read_rows(
      reader, common,
      [&](RowParser& row) {
        TdoaMeas m;
        const std::string_view id_a = row.text(c_a, "idA");
        const std::string_view id_b = row.text(c_b, "idB");
        m.ddiff = row.number(c_d, "ddiff");
        m.sigma = read_sigma(row, common.c_sigma);
        m.anchor_a = resolve(row, anchors, id_a);
        m.anchor_b = resolve(row, anchors, id_b);
        if (row.ok() && m.anchor_a == m.anchor_b)
          row.fail(IssueKind::kInvalidValue,
                   fmt::format("idA and idB are the same anchor '{}'", excerpt(id_a)));
        return m;
      },
      sink);
}

void read_aoas(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink) {
  const Common common(reader, {});
  const int c_sensor = reader.require("sensor");
  const int c_az = reader.require("azimuth");
  const int c_el = reader.require("elevation");
  return read_rows(
      reader, common,
      [&](RowParser& row) {
        AoaMeas m;
        const std::string_view id = row.text(c_sensor, "sensor");
        m.azimuth = row.number(c_az, "azimuth");
        m.elevation = row.number(c_el, "elevation");
        m.sigma = read_sigma(row, common.c_sigma);
        m.sensor = resolve(row, anchors, id);
        return m;
      },
      sink);
}

void read_heights(CsvReader& reader, const RecordSink& sink) {
  const Common common(reader, {});
  const int c_z = reader.require("z");
  return read_rows(
      reader, common,
      [&](RowParser& row) {
        HeightMeas m;
        m.z = row.number(c_z, "z");
        m.sigma = read_sigma(row, common.c_sigma);
        return m;
      },
      sink);
}

std::vector<MeasRecord> read_ranges(CsvReader& reader, const AnchorSet& anchors) {
  std::vector<MeasRecord> out;
  read_ranges(reader, anchors, push_to(out));
  return out;
}

std::vector<MeasRecord> read_tdoas(CsvReader& reader, const AnchorSet& anchors,
                                   std::string_view default_tag) {
  std::vector<MeasRecord> out;
  read_tdoas(reader, anchors, default_tag, push_to(out));
  return out;
}

std::vector<MeasRecord> read_aoas(CsvReader& reader, const AnchorSet& anchors) {
  std::vector<MeasRecord> out;
  read_aoas(reader, anchors, push_to(out));
  return out;
}

std::vector<MeasRecord> read_heights(CsvReader& reader) {
  std::vector<MeasRecord> out;
  read_heights(reader, push_to(out));
  return out;
}

std::vector<MeasRecord> read_ranges(const std::filesystem::path& path, const AnchorSet& anchors,
                                    Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_ranges(reader, anchors);
}

std::vector<MeasRecord> read_tdoas(const std::filesystem::path& path, const AnchorSet& anchors,
                                   Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_tdoas(reader, anchors);
}

std::vector<MeasRecord> read_aoas(const std::filesystem::path& path, const AnchorSet& anchors,
                                  Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_aoas(reader, anchors);
}

void write_ranges(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors) {
  out << "t,tag,anchor,range,sigma\n";
  for (const auto& r : records)
    if (const auto* m = r.range())
      fmt::print(out, "{},{},{},{},{}\n", r.t, r.tag, id_of(anchors, m->anchor), m->range, m->sigma);
}

void write_tdoas(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors) {
  out << "t,tag,idA,idB,ddiff,sigma\n";
  for (const auto& r : records)
    if (const auto* m = r.tdoa())
      fmt::print(out, "{},{},{},{},{},{}\n", r.t, r.tag, id_of(anchors, m->anchor_a),
                 id_of(anchors, m->anchor_b), m->ddiff, m->sigma);
}

void write_aoas(std::ostream& out, std::span<const MeasRecord> records, const AnchorSet& anchors) {
  out << "t,tag,sensor,azimuth,elevation,sigma\n";
  for (const auto& r : records)
    if (const auto* m = r.aoa())
      fmt::print(out, "{},{},{},{},{},{}\n", r.t, r.tag, id_of(anchors, m->sensor), m->azimuth, m->elevation,
                 m->sigma);
}

void write_heights(std::ostream& out, std::span<const MeasRecord> records) {
  out << "t,tag,z,sigma\n";
  for (const auto& r : records)
    if (const auto* m = r.height()) fmt::print(out, "{},{},{},{}\n", r.t, r.tag, m->z, m->sigma);
}

}  // namespace rtls::io
