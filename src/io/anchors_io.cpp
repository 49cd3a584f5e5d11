#include "rtls/io/anchors_io.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

namespace rtls::io {

AnchorSet read_anchors(CsvReader& reader) {
  const int c_id = reader.require("id");
  const int c_x = reader.require("x");
  const int c_y = reader.require("y");
  const int c_z = reader.require("z");
  const int c_delay = reader.header().find("delay");
  AnchorSet anchors;
  while (reader.next()) {
    RowParser row(reader);
    Anchor a;
    a.id = std::string(row.text(c_id, "id"));
    a.position = {row.number(c_x, "x"), row.number(c_y, "y"), row.number(c_z, "z")};
    a.antenna_delay = row.number_or(c_delay, "delay", 0.0);
    if (row.ok() && a.id.find(';') != std::string::npos)
      row.fail(IssueKind::kInvalidValue, fmt::format("anchor id '{}' contains ';'", excerpt(a.id)));
    // Files we write put the id first, where a '#' would turn the row into a comment.
    if (row.ok() && !a.id.empty() && a.id.front() == '#')
      row.fail(IssueKind::kInvalidValue, fmt::format("anchor id '{}' starts with '#'", excerpt(a.id)));
    if (row.ok() && anchors.find(a.id))
      row.fail(IssueKind::kDuplicateId, fmt::format("anchor id '{}' defined twice", excerpt(a.id)));
    if (!row.accept()) continue;
    // Kept (two radios on one bracket are possible), but said: an exact repeat of another anchor's
    // coordinates is more often a copy-paste slip, and it adds no geometry.
    for (const Anchor& b : anchors.all())
      if (b.position == a.position) {
        reader.diagnostics().report(
            reader.file(), reader.line(), IssueKind::kSamePosition,
            fmt::format("anchor '{}' is at exactly the position of '{}'", excerpt(a.id), excerpt(b.id)));
        break;
      }
    anchors.add(std::move(a));
  }
  return anchors;
}

AnchorSet read_anchors(const std::filesystem::path& path, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_anchors(reader);
}

void write_anchors(std::ostream& out, const AnchorSet& anchors) {
  out << "id,x,y,z,delay\n";
  for (const auto& a : anchors.all())
    fmt::print(out, "{},{},{},{},{}\n", a.id, a.position.x(), a.position.y(), a.position.z(),
               a.antenna_delay);
}

}  // namespace rtls::io
