// libFuzzer target: the CSV readers of src/io. The first input byte picks the reader (low nibble, see
// kReaders), the policy (bit 0x40 set = strict) and the line limit (bit 0x80 set = 48 bytes instead of
// io::kMaxLineBytes, so that over-long lines are reached); the rest is the file text. Invariants:
//   - the only exception is io::ReadError, and it is thrown only for a fatal issue or, in strict mode,
//     for an error; the issue it carries was counted by the Diagnostics;
//   - lenient: every data row (not blank, not a comment) is either accepted or reported exactly once,
//     at its own line, by a model of the reader's line rules (BOM, CRLF, line limit) kept here;
//     strict without an exception: no issue at all;
//   - every issue message is valid UTF-8 without control characters (input is quoted via excerpt());
//   - every accepted record is sane: finite numbers where the format requires them, anchor indices
//     inside the anchor set, a non-empty tag, non-decreasing t per tag, ids without ';';
//   - writing the accepted records with the library's writer and reading that text back (strict)
//     gives exactly the same records (where the format has a writer).
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_check.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/arrival_log_io.hpp"
#include "rtls/io/fixes_io.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/inter_anchor_io.hpp"
#include "rtls/io/measurements_io.hpp"
#include "rtls/io/rx_diagnostics_io.hpp"
#include "rtls/io/track_io.hpp"
#include "rtls/io/twr_log_io.hpp"
#include "rtls/ranging/dw1000_time.hpp"

namespace {

using namespace rtls;
using io::Diagnostics;
using io::IssueKind;

enum Reader : int {
  kAnchors,
  kMeasAuto,
  kRanges,
  kTdoa,
  kAoa,
  kUtilTdoa,
  kBielefeld,
  kInterAnchor,
  kFixes,
  kTrack,
  kRxDiagnostics,
  kTwrLog,
  kArrivalLog,
  kHeights,
  kReaders
};

const AnchorSet& site() {
  static const AnchorSet s({{"A1", Vec3(0, 0, 2), 0.0},
                            {"A2", Vec3(10, 0, 2), 1e-9},
                            {"A3", Vec3(10, 8, 2), 0.0},
                            {"0", Vec3(0, 8, 3), 0.0},
                            {"1", Vec3(5, 4, 3), 0.0},
                            {"2", Vec3(2, 2, 1), 0.0},
                            {"3", Vec3(8, 6, 1), 0.0},
                            {"S1", Vec3(5, 4, 3), 0.0}});
  return s;
}

bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool trimmed_blank_or_comment(std::string_view line) {
  const auto b = line.find_first_not_of(" \t\r");
  return b == std::string_view::npos || line[b] == '#';
}

/// The lines of the text as the reader must see them, modelled independently of it (csv.hpp): LF or
/// CRLF line ends, a UTF-8 BOM skipped at the start, blank and '#' lines skipped, a line longer than
/// max_line bytes (without its line end) skipped as a comment if it starts like one, else a fatal
/// header or a kLineTooLong data row. Rows counts the data rows, too long ones included.
struct Layout {
  int header_line = 0;
  bool header_too_long = false;
  int rows = 0;
  int lines = 0;
};
Layout layout(std::string_view text, size_t max_line) {
  Layout l;
  size_t start = 0;
  while (start < text.size() && !l.header_too_long) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++l.lines;
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    const bool cut = line.size() >= max_line + 2;  // the reader's buffer fills before the line end
    if (cut) line = line.substr(0, max_line + 1);
    if (l.lines == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
    if (!cut && line.ends_with('\r')) line.remove_suffix(1);
    if (cut || line.size() > max_line) {
      const auto b = line.find_first_not_of(" \t");
      if (b != std::string_view::npos && line[b] == '#') continue;  // an over-long comment
      if (l.header_line == 0)
        l.header_too_long = true;
      else
        ++l.rows;
      continue;
    }
    if (trimmed_blank_or_comment(line)) continue;
    if (l.header_line == 0)
      l.header_line = l.lines;
    else
      ++l.rows;
  }
  return l;
}

/// Issues as the listener saw them, split into header-level ones and the ones on data rows.
struct Seen {
  int header_issues = 0;
  std::map<int, int> row_issues;  ///< line → number of issues there
  int total = 0;
};

void check_time_order(std::map<std::string, double>& last, const std::string& tag, double t) {
  const auto it = last.find(tag);
  if (it != last.end()) FUZZ_CHECK(t >= it->second);
  last[tag] = t;
}

bool valid_anchor(int index) { return index >= 0 && index < site().size(); }

// ---- per-reader invariants and round trips -------------------------------------------------------

size_t check_records(const std::vector<io::MeasRecord>& records, bool tag_required) {
  std::map<std::string, double> last;
  for (const auto& r : records) {
    FUZZ_CHECK(std::isfinite(r.t));
    if (tag_required) FUZZ_CHECK(!r.tag.empty());
    check_time_order(last, r.tag, r.t);
    if (const auto* m = r.range()) {
      FUZZ_CHECK(valid_anchor(m->anchor) && std::isfinite(m->range));
      FUZZ_CHECK(std::isfinite(m->sigma) && m->sigma >= 0.0);
    } else if (const auto* m = r.tdoa()) {
      FUZZ_CHECK(valid_anchor(m->anchor_a) && valid_anchor(m->anchor_b) && m->anchor_a != m->anchor_b);
      FUZZ_CHECK(std::isfinite(m->ddiff) && std::isfinite(m->sigma) && m->sigma >= 0.0);
    } else if (const auto* m = r.aoa()) {
      FUZZ_CHECK(valid_anchor(m->sensor) && std::isfinite(m->azimuth) && std::isfinite(m->elevation));
      FUZZ_CHECK(std::isfinite(m->sigma) && m->sigma >= 0.0);
    } else {
      const auto* h = r.height();
      FUZZ_CHECK(h != nullptr && std::isfinite(h->z) && std::isfinite(h->sigma) && h->sigma >= 0.0);
    }
  }
  std::set<int> lines;
  for (const auto& r : records) lines.insert(r.line);
  return lines.size();
}

bool same_record(const io::MeasRecord& a, const io::MeasRecord& b) {
  if (!same(a.t, b.t) || a.tag != b.tag || a.meas.index() != b.meas.index()) return false;
  if (const auto* x = a.range()) {
    const auto* y = b.range();
    return x->anchor == y->anchor && same(x->range, y->range) && same(x->sigma, y->sigma);
  }
  if (const auto* x = a.tdoa()) {
    const auto* y = b.tdoa();
    return x->anchor_a == y->anchor_a && x->anchor_b == y->anchor_b && same(x->ddiff, y->ddiff) &&
           same(x->sigma, y->sigma);
  }
  if (const auto* x = a.height()) {
    const auto* y = b.height();
    return same(x->z, y->z) && same(x->sigma, y->sigma);
  }
  const auto* x = a.aoa();
  const auto* y = b.aoa();
  return x->sensor == y->sensor && same(x->azimuth, y->azimuth) && same(x->elevation, y->elevation) &&
         same(x->sigma, y->sigma);
}

/// Writes the records (all of one kind) and reads them back strictly: the same records must come back.
void round_trip_records(const std::vector<io::MeasRecord>& records) {
  if (records.empty()) return;
  std::ostringstream out;
  std::vector<io::MeasRecord> again;
  Diagnostics diag(io::Policy::kStrict);
  if (records.front().range()) io::write_ranges(out, records, site());
  if (records.front().tdoa()) io::write_tdoas(out, records, site());
  if (records.front().aoa()) io::write_aoas(out, records, site());
  if (records.front().height()) io::write_heights(out, records);
  std::istringstream in(out.str());
  io::CsvReader reader(in, "again", diag);
  if (records.front().range()) again = io::read_ranges(reader, site());
  if (records.front().tdoa()) again = io::read_tdoas(reader, site());
  if (records.front().aoa()) again = io::read_aoas(reader, site());
  if (records.front().height()) again = io::read_heights(reader);
  FUZZ_CHECK(diag.empty() && again.size() == records.size());
  for (size_t i = 0; i < records.size(); ++i) FUZZ_CHECK(same_record(records[i], again[i]));
}

size_t check_anchors(const AnchorSet& anchors) {
  std::set<std::string> ids;
  for (const auto& a : anchors.all()) {
    FUZZ_CHECK(!a.id.empty() && a.id.find(';') == std::string::npos && ids.insert(a.id).second);
    FUZZ_CHECK(a.position.allFinite() && std::isfinite(a.antenna_delay));
  }
  std::ostringstream out;
  io::write_anchors(out, anchors);
  std::istringstream in(out.str());
  Diagnostics diag(io::Policy::kStrict);
  io::CsvReader reader(in, "again", diag);
  const AnchorSet again = io::read_anchors(reader);
  // A repeated position is a warning (kept, said) the first read gave as well; nothing else may come.
  FUZZ_CHECK(diag.errors() == 0 && diag.warnings() == diag.count(IssueKind::kSamePosition) &&
             again.size() == anchors.size());
  for (int i = 0; i < anchors.size(); ++i)
    FUZZ_CHECK(again[i].id == anchors[i].id && again[i].position == anchors[i].position &&
               again[i].antenna_delay == anchors[i].antenna_delay);
  return static_cast<size_t>(anchors.size());
}

size_t check_inter_anchor(const std::vector<InterAnchorRange>& ranges) {
  for (const auto& r : ranges) {
    FUZZ_CHECK(!r.a.empty() && !r.b.empty() && r.a != r.b);
    FUZZ_CHECK(r.a.find(';') == std::string::npos && r.b.find(';') == std::string::npos);
    FUZZ_CHECK(std::isfinite(r.range) && r.range >= 0.0 && std::isfinite(r.t));
    FUZZ_CHECK(std::isfinite(r.sigma) && r.sigma >= 0.0);
  }
  std::ostringstream out;
  io::write_inter_anchor(out, ranges);
  std::istringstream in(out.str());
  Diagnostics diag(io::Policy::kStrict);
  io::CsvReader reader(in, "again", diag);
  const auto again = io::read_inter_anchor(reader);
  FUZZ_CHECK(diag.empty() && again.size() == ranges.size());
  for (size_t i = 0; i < ranges.size(); ++i)
    FUZZ_CHECK(again[i].a == ranges[i].a && again[i].b == ranges[i].b &&
               same(again[i].range, ranges[i].range) && same(again[i].sigma, ranges[i].sigma) &&
               same(again[i].t, ranges[i].t));
  return ranges.size();
}

size_t check_fixes(const std::vector<Fix>& fixes) {
  std::map<std::string, double> last;
  for (const auto& f : fixes) {
    FUZZ_CHECK(std::isfinite(f.t) && !f.tag.empty() && f.p.allFinite());
    FUZZ_CHECK(method_from_name(method_name(f.method)) == f.method);
    FUZZ_CHECK(std::abs(f.n_meas) <= 1000000000 && std::abs(f.iterations) <= 1000000000);
    FUZZ_CHECK(flags_from_string(flags_to_string(f.flags)) == f.flags);
    for (const auto& id : f.anchors) FUZZ_CHECK(!id.empty() && id.find(';') == std::string::npos);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) FUZZ_CHECK(same(f.cov(r, c), f.cov(c, r)));
    check_time_order(last, f.tag, f.t);
  }
  std::ostringstream out;
  io::write_fixes(out, fixes);
  std::istringstream in(out.str());
  Diagnostics diag(io::Policy::kStrict);
  io::CsvReader reader(in, "again", diag);
  const auto again = io::read_fixes(reader);
  FUZZ_CHECK(diag.empty() && again.size() == fixes.size());
  for (size_t i = 0; i < fixes.size(); ++i) {
    const Fix &a = fixes[i], &b = again[i];
    bool ok = same(a.t, b.t) && a.tag == b.tag && a.p == b.p && a.method == b.method &&
              a.n_meas == b.n_meas && same(a.residual, b.residual) && a.flags == b.flags &&
              a.iterations == b.iterations && a.anchors == b.anchors;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) ok = ok && same(a.cov(r, c), b.cov(r, c));
    FUZZ_CHECK(ok);
  }
  return fixes.size();
}

size_t check_track(const std::vector<eval::TrackPoint>& points) {
  std::map<std::string, double> last;
  for (const auto& p : points) {
    FUZZ_CHECK(std::isfinite(p.t) && std::isfinite(p.p.x()) && std::isfinite(p.p.y()) &&
               !std::isinf(p.p.z()));
    check_time_order(last, p.tag, p.t);
  }
  std::ostringstream out;
  io::write_track(out, points);
  std::istringstream in(out.str());
  Diagnostics diag(io::Policy::kStrict);
  io::CsvReader reader(in, "again", diag);
  const auto again = io::read_track(reader);
  FUZZ_CHECK(diag.empty() && again.size() == points.size());
  for (size_t i = 0; i < points.size(); ++i)
    FUZZ_CHECK(same(again[i].t, points[i].t) && again[i].tag == points[i].tag &&
               same(again[i].p.x(), points[i].p.x()) && same(again[i].p.y(), points[i].p.y()) &&
               same(again[i].p.z(), points[i].p.z()));
  return points.size();
}

size_t check_rx(const std::vector<RxDiagnostics>& rows) {
  std::map<std::string, double> last;
  for (const auto& d : rows) {
    FUZZ_CHECK(std::isfinite(d.t) && !d.tag.empty() && !d.anchor.empty());
    FUZZ_CHECK(std::isfinite(d.fp_power) && std::isfinite(d.rx_power));
    FUZZ_CHECK(d.los == -1 || d.los == 0 || d.los == 1);
    FUZZ_CHECK(std::isnan(d.excess) || (std::isfinite(d.excess) && d.excess >= 0.0));
    FUZZ_CHECK(std::isnan(d.rxpacc) || (std::isfinite(d.rxpacc) && d.rxpacc >= 0.0));
    for (double v : {d.fp_ampl1, d.fp_ampl2, d.fp_ampl3, d.cir_power, d.std_noise})
      FUZZ_CHECK(!std::isinf(v));
    check_time_order(last, d.tag, d.t);
  }
  std::ostringstream out;
  io::write_rx_diagnostics(out, rows);
  std::istringstream in(out.str());
  Diagnostics diag(io::Policy::kStrict);
  io::CsvReader reader(in, "again", diag);
  const auto again = io::read_rx_diagnostics(reader);
  FUZZ_CHECK(diag.empty() && again.size() == rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const RxDiagnostics &a = rows[i], &b = again[i];
    FUZZ_CHECK(same(a.t, b.t) && a.tag == b.tag && a.anchor == b.anchor && same(a.fp_power, b.fp_power) &&
               same(a.rx_power, b.rx_power) && same(a.fp_ampl1, b.fp_ampl1) && same(a.fp_ampl2, b.fp_ampl2) &&
               same(a.fp_ampl3, b.fp_ampl3) && same(a.cir_power, b.cir_power) && same(a.rxpacc, b.rxpacc) &&
               same(a.std_noise, b.std_noise) && a.los == b.los && same(a.excess, b.excess));
  }
  return rows.size();
}

size_t check_twr(const std::vector<io::MeasRecord>& records, const io::TwrLogOptions& options) {
  check_records(records, true);
  for (const auto& r : records) {
    const auto* m = r.range();
    FUZZ_CHECK(m != nullptr);
    FUZZ_CHECK(m->range >= options.range.min_range && m->range <= options.range.max_range);
  }
  return records.size();
}

size_t check_arrivals(const io::ArrivalLog& log) {
  FUZZ_CHECK(log.events.size() == log.lines.size());
  for (const auto& e : log.events) {
    FUZZ_CHECK(valid_anchor(e.anchor) && e.rx <= ranging::kDwMask);
    if (e.kind == ranging::RawArrival::Kind::kSync) {
      FUZZ_CHECK(valid_anchor(e.source) && e.source != e.anchor && e.tx <= ranging::kDwMask);
    } else {
      FUZZ_CHECK(e.source >= 0 && static_cast<size_t>(e.source) < log.tags.size());
    }
  }
  // The assembled TDOAs of whatever was read: finite, between two distinct anchors, of a known tag.
  const auto result = io::assemble_tdoa(log, site(), ranging::TdoaPipelineOptions{});
  double previous = -std::numeric_limits<double>::infinity();
  for (const auto& r : result.records) {
    const auto* m = r.tdoa();
    FUZZ_CHECK(m != nullptr && std::isfinite(r.t) && r.t >= previous);
    FUZZ_CHECK(std::find(log.tags.begin(), log.tags.end(), r.tag) != log.tags.end());
    FUZZ_CHECK(valid_anchor(m->anchor_a) && valid_anchor(m->anchor_b) && m->anchor_a != m->anchor_b);
    FUZZ_CHECK(std::isfinite(m->ddiff) && std::isfinite(m->sigma));
    previous = r.t;
  }
  return log.events.size();
}

/// Runs one reader; returns the number of accepted rows (for Bielefeld: rows with at least one range).
size_t run(int which, io::CsvReader& reader) {
  switch (which) {
    case kAnchors:
      return check_anchors(io::read_anchors(reader));
    case kMeasAuto:
    case kRanges:
    case kTdoa:
    case kAoa:
    case kUtilTdoa:
    case kBielefeld:
    case kHeights: {
      std::optional<io::Format> format;
      if (which == kRanges) format = io::Format::kRanges;
      if (which == kTdoa) format = io::Format::kTdoa;
      if (which == kAoa) format = io::Format::kAoa;
      if (which == kUtilTdoa) format = io::Format::kUtilTdoa;
      if (which == kBielefeld) format = io::Format::kBielefeldTwr;
      if (which == kHeights) format = io::Format::kHeights;
      const auto records = io::read_measurements(reader, site(), format);
      const size_t rows = check_records(records, true);
      round_trip_records(records);
      return rows;
    }
    case kInterAnchor:
      return check_inter_anchor(io::read_inter_anchor(reader));
    case kFixes:
      return check_fixes(io::read_fixes(reader));
    case kTrack:
      return check_track(io::read_track(reader));
    case kRxDiagnostics:
      return check_rx(io::read_rx_diagnostics(reader));
    case kTwrLog: {
      const io::TwrLogOptions options;
      return check_twr(io::read_twr_log(reader, site(), options), options);
    }
    case kArrivalLog:
      return check_arrivals(io::read_arrival_log(reader, site()));
    default:
      return 0;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int which = (data[0] & 0x0F) % kReaders;
  const bool strict = (data[0] & 0x40) != 0;
  const size_t max_line = (data[0] & 0x80) != 0 ? 48 : io::kMaxLineBytes;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const Layout lay = layout(text, max_line);

  Diagnostics diag(strict ? io::Policy::kStrict : io::Policy::kLenient);
  Seen seen;
  diag.set_listener([&](const io::Issue& issue) {
    ++seen.total;
    FUZZ_CHECK(issue.file == "fuzz.csv" && !issue.message.empty());
    FUZZ_CHECK(rtls::fuzz::valid_utf8(issue.message));
    for (const char c : issue.message) FUZZ_CHECK(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f);
    FUZZ_CHECK(issue.line >= 0 && issue.line <= lay.lines);
    if (issue.kind == IssueKind::kSamePosition) {  // a warning on a row that is kept: not a bad row
      FUZZ_CHECK(which == kAnchors && io::severity(issue.kind) == io::Severity::kWarning);
      return;
    }
    if (issue.line == 0 || issue.line == lay.header_line)
      ++seen.header_issues;
    else
      ++seen.row_issues[issue.line];
  });
  std::istringstream in(text);
  size_t accepted = 0;
  try {
    io::CsvReader reader(in, "fuzz.csv", diag, max_line);
    FUZZ_CHECK(reader.header_line() == lay.header_line);
    accepted = run(which, reader);
  } catch (const io::ReadError& e) {
    if (e.issue().file == "again") {  // reading back what the writer wrote must not fail
      std::fprintf(stderr, "invariant failed: round trip: %s\n", e.what());
      std::abort();
    }
    const auto severity = io::severity(e.issue().kind);
    FUZZ_CHECK(severity == io::Severity::kFatal || (strict && severity == io::Severity::kError));
    FUZZ_CHECK(diag.count(e.issue().kind) >= 1 &&
               e.issue().str().starts_with(e.what()));  // what() stops at a NUL
    if (lay.header_line == 0) FUZZ_CHECK(e.issue().kind == IssueKind::kMissingColumn);
    return 0;
  }
  FUZZ_CHECK(seen.total == diag.total());
  FUZZ_CHECK(diag.count(IssueKind::kMissingColumn) == 0 && diag.count(IssueKind::kUnknownFormat) == 0);
  FUZZ_CHECK(lay.header_line > 0 && !lay.header_too_long);  // no header, or an over-long one, is fatal
  for (const auto& [line, n] : seen.row_issues) FUZZ_CHECK(n == 1);  // a bad row is reported once
  const int bad_rows = static_cast<int>(seen.row_issues.size());
  if (strict) {
    FUZZ_CHECK(diag.errors() == seen.header_issues && bad_rows == 0);
  }
  if (which == kBielefeld || which == kAnchors) {
    // Bielefeld: a row whose fields are all empty is accepted but yields nothing; anchors: accepted
    // rows = anchors.
    FUZZ_CHECK(static_cast<int>(accepted) + bad_rows <= lay.rows);
    if (which == kAnchors) FUZZ_CHECK(static_cast<int>(accepted) + bad_rows == lay.rows);
  } else if (which == kMeasAuto) {
    FUZZ_CHECK(static_cast<int>(accepted) + bad_rows <= lay.rows);
  } else {
    FUZZ_CHECK(static_cast<int>(accepted) + bad_rows == lay.rows);
  }
  // Header-level issues exist only for the unknown anchor columns of a Bielefeld file.
  if (seen.header_issues > 0) FUZZ_CHECK(which == kBielefeld || which == kMeasAuto);
  return 0;
}
