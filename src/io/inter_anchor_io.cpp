#include "rtls/io/inter_anchor_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

namespace rtls::io {

std::vector<InterAnchorRange> read_inter_anchor(CsvReader& reader) {
  const int c_a = reader.require("idA");
  const int c_b = reader.require("idB");
  const int c_range = reader.require("range");
  const int c_sigma = reader.header().find("sigma");
  const int c_t = reader.header().find("t");
  std::vector<InterAnchorRange> out;
  while (reader.next()) {
    RowParser row(reader);
    InterAnchorRange r;
    r.a = std::string(row.text(c_a, "idA"));
    r.b = std::string(row.text(c_b, "idB"));
    r.range = row.number(c_range, "range");
    r.sigma = row.number_or(c_sigma, "sigma", 0.0);
    r.t = row.number_or(c_t, "t", 0.0);
    if (row.ok() && r.a == r.b)
      row.fail(IssueKind::kInvalidValue,
               fmt::format("idA == idB ('{}'): a range needs two anchors", excerpt(r.a)));
    if (row.ok() && (r.a.find(';') != std::string::npos || r.b.find(';') != std::string::npos))
      row.fail(IssueKind::kInvalidValue, "anchor id contains ';'");
    if (row.ok() && r.range < 0)
      row.fail(IssueKind::kInvalidValue, fmt::format("negative range {}", r.range));
    if (row.ok() && row.has(c_sigma) && r.sigma <= 0)
      row.fail(IssueKind::kInvalidValue, fmt::format("sigma must be > 0, got {}", r.sigma));
    if (!row.accept()) continue;
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<InterAnchorRange> read_inter_anchor(const std::filesystem::path& path, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_inter_anchor(reader);
}

void write_inter_anchor(std::ostream& out, std::span<const InterAnchorRange> ranges) {
  out << "t,idA,idB,range,sigma\n";
  for (const auto& r : ranges) {
    if (r.sigma > 0)
      fmt::print(out, "{},{},{},{},{}\n", r.t, r.a, r.b, r.range, r.sigma);
    else
      fmt::print(out, "{},{},{},{},\n", r.t, r.a, r.b, r.range);
  }
}

}  // namespace rtls::io
