#include "rtls/serve/history_export.hpp"

#include <fmt/format.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "rtls/serve/fix_json.hpp"
#include "sqlite_rows.hpp"

namespace rtls::serve {
namespace {

using detail::Stmt;

// History's column order (src/serve/history.cpp); decode() reads by these indices. The reader keeps
// its own copy because history.cpp is the writer's and this file must never open the file for writing.
constexpr const char* kSelect =
    "SELECT tag, t, x, y, z, cov_xx, cov_xy, cov_xz, cov_yy, cov_yz, cov_zz, floor, method, flags, n_meas, "
    "residual, iterations, anchors, stored FROM fixes WHERE tag = ?1 AND t >= ?2 AND t <= ?3 ORDER BY t, id";

// Resets a statement however the read ends, so that its read transaction never outlives the read.
struct ResetOnExit {
  sqlite3_stmt* s;
  ~ResetOnExit() {
    sqlite3_reset(s);
    sqlite3_clear_bindings(s);
  }
};

// A path as an SQLite URI: the characters a URI gives meaning to are percent-encoded.
std::string file_uri(const std::string& path) {
  std::string uri = "file:";
  for (const char c : path) {
    if (c == '?' || c == '#' || c == '%' || static_cast<unsigned char>(c) < 0x20)
      uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
    else
      uri += c;
  }
  return uri + "?mode=ro";
}

}  // namespace

// A read-only connection to a WAL database whose server is stopped creates the -wal and -shm files
// SQLite needs, and leaves them. Made by root, they would stop the service's own user from opening its
// history at the next start, so they get the database file's owner and mode.
class SideFiles {
 public:
  explicit SideFiles(const std::string& db) : db_(db) {
    for (const char* suffix : {"-wal", "-shm"})
      if (struct stat st; ::stat((db + suffix).c_str(), &st) != 0) created_.push_back(db + suffix);
  }
  void adopt_owner() const {
    struct stat owner;
    if (::stat(db_.c_str(), &owner) != 0) return;
    for (const auto& path : created_) {
      struct stat st;
      if (::stat(path.c_str(), &st) != 0 || (st.st_uid == owner.st_uid && st.st_gid == owner.st_gid))
        continue;
      // Best effort: an exporter that may not chown made files its own user can open anyway.
      if (::chown(path.c_str(), owner.st_uid, owner.st_gid) == 0) ::chmod(path.c_str(), owner.st_mode & 0666);
    }
  }

 private:
  std::string db_;
  std::vector<std::string> created_;
};

struct HistoryReader::Impl {
  std::string where;
  sqlite3* db = nullptr;
  mutable Stmt first_tag, next_tag, rows;
  std::unique_ptr<SideFiles> side;

  ~Impl() {
    // The statements first: a connection with statements left open does not close.
    sqlite3_finalize(first_tag.s);
    sqlite3_finalize(next_tag.s);
    sqlite3_finalize(rows.s);
    first_tag.s = next_tag.s = rows.s = nullptr;
    sqlite3_close_v2(db);
    if (side) side->adopt_owner();
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw HistoryError(where + ": " + what + (db ? std::string(": ") + sqlite3_errmsg(db) : ""));
  }

  bool prepare(Stmt& st, const char* sql) const {
    return sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &st.s, nullptr) == SQLITE_OK;
  }

  void open() {
    std::error_code ec;
    const auto status = std::filesystem::status(where, ec);
    if (!std::filesystem::exists(status)) throw HistoryError(where + ": no such file");
    if (std::filesystem::is_directory(status))
      throw HistoryError(where + ": is a directory, not a history file");
    side = std::make_unique<SideFiles>(where);
    if (sqlite3_open_v2(file_uri(where).c_str(), &db,
                        SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK)
      fail("cannot open for reading");
    sqlite3_busy_timeout(db, 2000);
    // The first statement reads the header: a file that is not a database fails here.
    Stmt version;
    if (!prepare(version, "PRAGMA user_version") || sqlite3_step(version.s) != SQLITE_ROW)
      throw HistoryError(where + ": " + sqlite3_errmsg(db));
    const int v = sqlite3_column_int(version.s, 0);
    if (v > detail::kHistorySchemaVersion)
      throw HistoryError(fmt::format("{}: schema version {} is newer than this build's ({})", where, v,
                                     detail::kHistorySchemaVersion));
    Stmt table;
    if (!prepare(table, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'fixes'"))
      fail("reading the schema");
    if (sqlite3_step(table.s) != SQLITE_ROW)
      throw HistoryError(where + ": not an rtls history (no table 'fixes')");
    if (!prepare(rows, kSelect)) fail("not an rtls history");
    // Hop from tag to tag along the (tag, t) index instead of scanning every row.
    if (!prepare(first_tag, "SELECT tag FROM fixes ORDER BY tag LIMIT 1") ||
        !prepare(next_tag, "SELECT tag FROM fixes WHERE tag > ?1 ORDER BY tag LIMIT 1"))
      fail("not an rtls history");
  }

  StoredFix decode(sqlite3_stmt* s) const { return detail::row_to_fix(s, where); }
};

HistoryReader::HistoryReader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->where = path.string();
  if (impl_->where.empty()) throw HistoryError("history: no database path given");
  impl_->open();
}

HistoryReader::~HistoryReader() = default;

std::vector<std::string> HistoryReader::tags() const {
  const Impl& d = *impl_;
  std::vector<std::string> out;
  for (sqlite3_stmt* s = d.first_tag.s;; s = d.next_tag.s) {
    ResetOnExit reset{s};
    if (s == d.next_tag.s)
      sqlite3_bind_text(s, 1, out.back().data(), static_cast<int>(out.back().size()), SQLITE_TRANSIENT);
    const int rc = sqlite3_step(s);
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) d.fail("listing the tags");
    out.push_back(detail::column_text(s, 0));
  }
  return out;
}

uint64_t HistoryReader::for_each(std::string_view tag, double from, double to,
                                 const std::function<void(const StoredFix&)>& row) const {
  const Impl& d = *impl_;
  sqlite3_stmt* s = d.rows.s;
  ResetOnExit reset{s};
  sqlite3_bind_text(s, 1, tag.data(), static_cast<int>(tag.size()), SQLITE_TRANSIENT);
  sqlite3_bind_double(s, 2, from);
  sqlite3_bind_double(s, 3, to);
  uint64_t n = 0;
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    row(d.decode(s));
    ++n;
  }
  if (rc != SQLITE_DONE) d.fail("reading the fixes of tag '" + std::string(tag) + "'");
  return n;
}

namespace {

void append_csv_row(std::string& line, const StoredFix& r) {
  const Fix& f = r.fix;
  const Mat3& c = f.cov;
  std::string anchors;
  for (size_t i = 0; i < f.anchors.size(); ++i) {
    if (i) anchors += ';';
    anchors += f.anchors[i];
  }
  // Shortest round-trip numbers and `nan`, as io::write_fix: the file reads back bit for bit.
  fmt::format_to(std::back_inserter(line),
                 "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", f.t, f.tag, f.p.x(),
                 f.p.y(), f.p.z(), c(0, 0), c(0, 1), c(0, 2), c(1, 1), c(1, 2), c(2, 2),
                 method_name(f.method), f.n_meas, f.residual, flags_to_string(f.flags), f.iterations, anchors,
                 r.floor, radius95(f.cov), std::sqrt(f.cov(2, 2)), format_utc(f.t), r.stored);
}

nlohmann::ordered_json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

void append_feature(std::string& line, const StoredFix& r) {
  const Fix& f = r.fix;
  using Json = nlohmann::ordered_json;
  Json geometry = nullptr;  // RFC 7946 §3.2: a feature without a location has a null geometry
  if (std::isfinite(f.p.x()) && std::isfinite(f.p.y())) {
    Json coordinates = {f.p.x(), f.p.y()};
    if (std::isfinite(f.p.z())) coordinates.push_back(f.p.z());
    geometry = {{"type", "Point"}, {"coordinates", std::move(coordinates)}};
  }
  const std::string time = format_utc(f.t);
  Json properties = {
      {"tag", f.tag},
      {"t", number_or_null(f.t)},
      {"time", time.empty() ? Json(nullptr) : Json(time)},
      {"floor", r.floor},
      {"radius", number_or_null(radius95(f.cov))},
      {"sigma_z", number_or_null(std::sqrt(f.cov(2, 2)))},
      {"cov",
       {number_or_null(f.cov(0, 0)), number_or_null(f.cov(0, 1)), number_or_null(f.cov(0, 2)),
        number_or_null(f.cov(1, 1)), number_or_null(f.cov(1, 2)), number_or_null(f.cov(2, 2))}},
      {"method", method_name(f.method)},
      {"flags", flags_to_string(f.flags)},
      {"n_meas", f.n_meas},
      {"residual", number_or_null(f.residual)},
      {"iterations", f.iterations},
      {"anchors", f.anchors},
      {"stored", number_or_null(r.stored)},
  };
  const Json feature = {
      {"type", "Feature"}, {"geometry", std::move(geometry)}, {"properties", std::move(properties)}};
  // Stored ids come from the network: invalid UTF-8 becomes U+FFFD rather than an exception.
  line += feature.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// "crs" is the 2008 GeoJSON member RFC 7946 dropped; a named "local" CRS is how omlox hubs mark
// coordinates that are site metres rather than WGS84 longitude and latitude.
constexpr std::string_view kGeoJsonHead =
    R"({"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"local"}},"features":[)";

}  // namespace

std::string_view export_csv_header() {
  return "t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags,iterations,anchors,"
         "floor,radius,sigma_z,time,stored";
}

ExportSummary export_history(const HistoryReader& reader, const ExportFilter& filter, ExportFormat format,
                             std::ostream& out) {
  std::vector<std::string> tags = filter.tags;
  if (tags.empty()) {
    tags = reader.tags();
  } else {
    std::sort(tags.begin(), tags.end());
    tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
  }
  const bool csv = format == ExportFormat::kCsv;
  if (csv)
    out << export_csv_header() << '\n';
  else
    out << kGeoJsonHead;
  ExportSummary sum;
  std::string line;
  for (const std::string& tag : tags) {
    const uint64_t before = sum.written;
    sum.read += reader.for_each(tag, filter.from, filter.to, [&](const StoredFix& r) {
      if (!filter.zones.empty() && std::none_of(filter.zones.begin(), filter.zones.end(),
                                                [&](const Zone& z) { return z.contains(r.fix.p); }))
        return;
      line.clear();
      if (csv) {
        append_csv_row(line, r);
      } else {
        line += sum.written ? ",\n" : "\n";
        append_feature(line, r);
      }
      out.write(line.data(), static_cast<std::streamsize>(line.size()));
      ++sum.written;
    });
    if (sum.written > before) ++sum.tags;
  }
  if (!csv) out << (sum.written ? "\n]}\n" : "]}\n");
  out.flush();
  return sum;
}

}  // namespace rtls::serve
