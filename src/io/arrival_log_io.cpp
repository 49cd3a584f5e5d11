#include "rtls/io/arrival_log_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "rtls/io/device_ticks.hpp"

namespace rtls::io {

ArrivalLog read_arrival_log(CsvReader& reader, const AnchorSet& anchors) {
  const int c_kind = reader.require("kind");
  const int c_anchor = reader.require("anchor");
  const int c_source = reader.require("source");
  const int c_seq = reader.require("seq");
  const int c_rx = reader.require("rx");
  const int c_tx = reader.header().find("tx");
  ArrivalLog log;
  while (reader.next()) {
    RowParser row(reader);
    ranging::RawArrival e;
    const std::string_view kind = row.text(c_kind, "kind");
    if (row.ok()) {
      if (kind == "blink")
        e.kind = ranging::RawArrival::Kind::kBlink;
      else if (kind == "sync")
        e.kind = ranging::RawArrival::Kind::kSync;
      else
        row.fail(IssueKind::kMalformed, fmt::format("unknown kind '{}' (blink, sync)", excerpt(kind)));
    }
    const std::string_view id = row.text(c_anchor, "anchor");
    const std::string_view source = row.text(c_source, "source");
    e.seq =
        static_cast<uint32_t>(read_unsigned(row, reader, c_seq, "seq", std::numeric_limits<uint32_t>::max()));
    e.rx = read_ticks(row, reader, c_rx, "rx");
    const bool sync = e.kind == ranging::RawArrival::Kind::kSync;
    if (sync) {
      if (row.ok() && c_tx < 0) row.fail(IssueKind::kMissingColumn, "sync row needs a 'tx' column");
      e.tx = read_ticks(row, reader, c_tx, "tx");
    }
    if (row.ok()) {
      if (const auto a = anchors.find(id))
        e.anchor = *a;
      else
        row.fail(IssueKind::kUnknownAnchor, fmt::format("unknown anchor '{}'", excerpt(id)));
    }
    if (row.ok() && sync) {
      if (const auto s = anchors.find(source))
        e.source = *s;
      else
        row.fail(IssueKind::kUnknownAnchor, fmt::format("unknown sync source anchor '{}'", excerpt(source)));
      if (row.ok() && e.source == e.anchor)
        row.fail(IssueKind::kInvalidValue,
                 fmt::format("anchor '{}' received its own sync packet", excerpt(id)));
    }
    if (!row.accept()) continue;
    if (!sync) {
      const auto it = std::find(log.tags.begin(), log.tags.end(), source);
      e.source = static_cast<int>(it - log.tags.begin());
      if (it == log.tags.end()) log.tags.emplace_back(source);
    }
    log.events.push_back(e);
    log.lines.push_back(reader.line());
  }
  return log;
}

ArrivalLog read_arrival_log(const std::filesystem::path& path, const AnchorSet& anchors, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_arrival_log(reader, anchors);
}

AssembleResult assemble_tdoa(const ArrivalLog& log, const AnchorSet& anchors,
                             const ranging::TdoaPipelineOptions& options) {
  AssembleResult result;
  ranging::TdoaPipeline pipeline(anchors, options);
  const auto sink = [&](const ranging::TdoaBlink& b) {
    for (int i = 0; i < b.count; ++i) {
      MeasRecord r;
      r.t = b.t;
      r.tag = log.tags[static_cast<size_t>(b.tag)];
      r.meas = b.tdoas[static_cast<size_t>(i)];
      result.records.push_back(std::move(r));
    }
  };
  for (const auto& e : log.events) pipeline.push(e, sink);
  pipeline.finish(sink);
  // Blinks close in order of their earliest arrival per window; keep the output in time order.
  std::stable_sort(result.records.begin(), result.records.end(),
                   [](const MeasRecord& a, const MeasRecord& b) { return a.t < b.t; });
  result.pipeline = pipeline.stats();
  result.assembly = pipeline.assembly_stats();
  result.sync = pipeline.sync_stats();
  result.gate = pipeline.gate_stats();
  for (int i = 0; i < anchors.size(); ++i) result.health.push_back(pipeline.sync().health(i, pipeline.now()));
  return result;
}

}  // namespace rtls::io
