#include "rtls/io/twr_log_io.hpp"

#include <fmt/format.h>

#include "rtls/io/device_ticks.hpp"

namespace rtls::io {

std::vector<MeasRecord> read_twr_log(CsvReader& reader, const AnchorSet& anchors, const TwrLogOptions& o) {
  const int c_t = reader.require("t");
  const int c_tag = reader.require("tag");
  const int c_anchor = reader.require("anchor");
  const int c_poll_tx = reader.require("poll_tx");
  const int c_poll_rx = reader.require("poll_rx");
  const int c_resp_tx = reader.require("resp_tx");
  const int c_resp_rx = reader.require("resp_rx");
  const int c_final_tx = reader.header().find("final_tx");
  const int c_final_rx = reader.header().find("final_rx");
  const int c_method = reader.header().find("method");
  std::vector<MeasRecord> out;
  TimeOrder order;
  while (reader.next()) {
    RowParser row(reader);
    MeasRecord r;
    r.t = row.number(c_t, "t");
    r.tag = std::string(row.text(c_tag, "tag"));
    r.line = reader.line();
    const std::string_view id = row.text(c_anchor, "anchor");
    ranging::TwrMethod method = o.method;
    if (row.has(c_method)) {
      const std::string_view name = row.text(c_method, "method");
      if (const auto m = ranging::parse_twr_method(name))
        method = *m;
      else
        row.fail(IssueKind::kMalformed,
                 fmt::format("unknown TWR method '{}' (ss, sds, altds, ads)", excerpt(name)));
    }
    ranging::TwrTimestamps ts;
    ts.poll_tx = read_ticks(row, reader, c_poll_tx, "poll_tx");
    ts.poll_rx = read_ticks(row, reader, c_poll_rx, "poll_rx");
    ts.resp_tx = read_ticks(row, reader, c_resp_tx, "resp_tx");
    ts.resp_rx = read_ticks(row, reader, c_resp_rx, "resp_rx");
    if (row.ok() && ranging::uses_final_message(method)) {
      if (c_final_tx < 0 || c_final_rx < 0)
        row.fail(IssueKind::kMalformed, fmt::format("method {} needs final_tx and final_rx columns",
                                                    ranging::twr_method_name(method)));
      ts.final_tx = read_ticks(row, reader, c_final_tx, "final_tx");
      ts.final_rx = read_ticks(row, reader, c_final_rx, "final_rx");
    }
    int anchor = -1;
    if (row.ok()) {
      if (const auto index = anchors.find(id))
        anchor = *index;
      else
        row.fail(IssueKind::kUnknownAnchor, fmt::format("unknown anchor '{}'", excerpt(id)));
    }
    if (row.ok()) {
      const auto b = ranging::AntennaDelays::symmetric(anchors[anchor].antenna_delay);
      const ranging::TwrRange range = ranging::range_from_timestamps(method, ts, o.tag_delays, b, o.range);
      if (range.status != ranging::TwrRangeStatus::kOk) {
        const auto& m = range.intervals;
        row.fail(
            IssueKind::kInvalidValue,
            fmt::format("{} exchange rejected: {} (round_a {:.9g} s, reply_b {:.9g} s, reply_a {:.9g} s, "
                        "round_b {:.9g} s, range {:.4f} m)",
                        ranging::twr_method_name(method), ranging::twr_range_status_name(range.status),
                        m.round_a, m.reply_b, m.reply_a, m.round_b, range.range));
      }
      RangeMeas meas;
      meas.anchor = anchor;
      meas.range = range.range;
      meas.sigma = o.sigma;
      r.meas = meas;
    }
    row.check_time(order, r.tag, r.t);
    if (!row.accept()) continue;
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<MeasRecord> read_twr_log(const std::filesystem::path& path, const AnchorSet& anchors,
                                     const TwrLogOptions& options, Diagnostics& diag) {
  auto in = open_input(path, diag);
  CsvReader reader(in, path.string(), diag);
  return read_twr_log(reader, anchors, options);
}

}  // namespace rtls::io
