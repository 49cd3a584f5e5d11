#include "rtls/io/importers.hpp"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "rtls/io/measurements_io.hpp"

namespace rtls::io {
namespace {

constexpr std::array<std::pair<Format, std::string_view>, 6> kFormatNames{{
    {Format::kRanges, "ranges"},
    {Format::kTdoa, "tdoa"},
    {Format::kAoa, "aoa"},
    {Format::kUtilTdoa, "util-tdoa"},
    {Format::kBielefeldTwr, "bielefeld-twr"},
    {Format::kHeights, "heights"},
}};

constexpr std::string_view kUtilTag = "0";

/// "d12" → "12"; empty if the name is not d<digits>.
std::string_view wide_range_anchor(std::string_view name) {
  if (name.size() < 2 || name.front() != 'd') return {};
  for (char c : name.substr(1))
    if (c < '0' || c > '9') return {};
  return name.substr(1);
}

bool has_all(const CsvHeader& h, std::initializer_list<std::string_view> names) {
  for (auto n : names)
    if (h.find(n) < 0) return false;
  return true;
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::string_view format_name(Format f) {
  for (const auto& [format, name] : kFormatNames)
    if (format == f) return name;
  return "unknown";
}

std::optional<Format> format_from_name(std::string_view name) {
  for (const auto& [format, n] : kFormatNames)
    if (n == name) return format;
  return std::nullopt;
}

std::vector<std::string_view> format_names() {
  std::vector<std::string_view> out;
  for (const auto& [format, name] : kFormatNames) out.push_back(name);
  return out;
}

std::optional<Format> detect_format(const CsvHeader& header) {
  if (header.find("t") < 0) return std::nullopt;
  if (has_all(header, {"anchor", "range"})) return Format::kRanges;
  if (has_all(header, {"idA", "idB", "ddiff"}))
    return header.find("tag") >= 0 ? Format::kTdoa : Format::kUtilTdoa;
  if (has_all(header, {"sensor", "azimuth", "elevation"})) return Format::kAoa;
  if (has_all(header, {"tag", "z"}) && header.find("x") < 0 && header.find("y") < 0) return Format::kHeights;
  for (const auto& n : header.names)
    if (!wide_range_anchor(n).empty()) return Format::kBielefeldTwr;
  return std::nullopt;
}

void read_bielefeld_twr(CsvReader& reader, const AnchorSet& anchors, const RecordSink& sink) {
  const int c_t = reader.require("t");
  const int c_tag = reader.header().find("tag");
  struct Column {
    int col;
    int anchor;
  };
  std::vector<Column> columns;
  bool any = false;
  for (int c = 0; c < reader.header().size(); ++c) {
    const std::string& name = reader.header().names[static_cast<size_t>(c)];
    const std::string_view id = wide_range_anchor(name);
    if (id.empty()) continue;
    any = true;
    if (const auto index = anchors.find(id)) {
      columns.push_back({c, *index});
    } else {
      reader.diagnostics().report(
          reader.file(), reader.header_line(), IssueKind::kUnknownAnchor,
          fmt::format("column {}: anchor '{}' is not in the anchor set; column ignored", excerpt(name),
                      excerpt(id)));
    }
  }
  if (!any) reader.require("d0");  // reports the missing range columns (fatal)

  TimeOrder order;
  std::vector<MeasRecord> round;
  while (reader.next()) {
    RowParser row(reader);
    const double t = row.number(c_t, "t");
    const std::string tag(c_tag >= 0 ? row.text(c_tag, "tag") : kUtilTag);
    round.clear();
    for (const auto& c : columns) {
      if (!row.has(c.col)) continue;  // empty field: this anchor was not measured in this round
      RangeMeas m;
      m.anchor = c.anchor;
      m.range = row.number(c.col, reader.header().names[static_cast<size_t>(c.col)]);
      round.push_back(MeasRecord{t, tag, m, reader.line()});
    }
    row.check_time(order, tag, t);
    if (!row.accept()) continue;
    for (auto& r : round) sink(std::move(r));
  }
}

std::vector<MeasRecord> read_bielefeld_twr(CsvReader& reader, const AnchorSet& anchors) {
  std::vector<MeasRecord> out;
  read_bielefeld_twr(reader, anchors, [&](MeasRecord&& r) { out.push_back(std::move(r)); });
  return out;
}

void read_measurements(CsvReader& reader, const AnchorSet& anchors, std::optional<Format> format,
                       const RecordSink& sink) {
  if (!format) format = detect_format(reader.header());
  if (!format)
    reader.diagnostics().report(
        reader.file(), reader.header_line(), IssueKind::kUnknownFormat,
        fmt::format("cannot detect the measurement format from the header '{}' (known: ranges, "
                    "tdoa, aoa, heights, util-tdoa, bielefeld-twr; see --format)",
                    excerpt(reader.header().joined())));
  switch (*format) {
    case Format::kRanges:
      return read_ranges(reader, anchors, sink);
    case Format::kTdoa:
      return read_tdoas(reader, anchors, {}, sink);
    case Format::kAoa:
      return read_aoas(reader, anchors, sink);
    case Format::kUtilTdoa:
      return read_tdoas(reader, anchors, kUtilTag, sink);
    case Format::kBielefeldTwr:
      return read_bielefeld_twr(reader, anchors, sink);
    case Format::kHeights:
      return read_heights(reader, sink);
  }
}

void read_measurements(const std::filesystem::path& path, const AnchorSet& anchors, Diagnostics& diag,
                       std::optional<Format> format, const RecordSink& sink) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  read_measurements(reader, anchors, format, sink);
}

std::vector<MeasRecord> read_measurements(CsvReader& reader, const AnchorSet& anchors,
                                          std::optional<Format> format) {
  std::vector<MeasRecord> out;
  read_measurements(reader, anchors, format, [&](MeasRecord&& r) { out.push_back(std::move(r)); });
  return out;
}

std::vector<MeasRecord> read_measurements(const std::filesystem::path& path, const AnchorSet& anchors,
                                          Diagnostics& diag, std::optional<Format> format) {
  std::vector<MeasRecord> out;
  read_measurements(path, anchors, diag, format, [&](MeasRecord&& r) { out.push_back(std::move(r)); });
  return out;
}

DatasetFiles dataset_files(const std::filesystem::path& measurements, Format format) {
  DatasetFiles files;
  files.measurements = measurements;
  const auto dir = measurements.parent_path();
  files.anchors = dir / "anchors.csv";
  const std::string name = measurements.filename().string();
  auto with_suffix = [&](std::string_view from, std::string_view to) -> std::filesystem::path {
    if (!ends_with(name, from)) return {};
    return dir / (name.substr(0, name.size() - from.size()) + std::string(to));
  };
  if (format == Format::kUtilTdoa) files.truth = with_suffix(".tdoa.csv", ".gt.csv");
  if (format == Format::kBielefeldTwr) files.truth = with_suffix(".ranges.csv", ".vicon.csv");
  return files;
}

}  // namespace rtls::io
