#include "rtls/serve/history_export.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rtls/io/fixes_io.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/fix_json.hpp"
#include "support/test_support.hpp"

namespace rtls::serve {
namespace {

constexpr double kT0 = 1797573600.0;  // 2026-12-18T06:00:00Z

Fix fix(const std::string& tag, double t, Vec3 p) {
  Fix f;
  f.tag = tag;
  f.t = t;
  f.p = p;
  f.cov << 0.04, 0.01, 0.0, 0.01, 0.09, 0.0, 0.0, 0.0, 0.25;
  f.method = Method::kEkf;
  f.n_meas = 4;
  f.residual = 0.125;
  f.iterations = 2;
  f.flags = fix_flag::kGated | fix_flag::kNlos;
  f.anchors = {"A1", "A2"};
  return f;
}

// T1 walks along x through a zone x ∈ [0, 5]; T2 stands at x = 10; T1's third fix has no residual.
std::filesystem::path write_history(const std::string& name) {
  HistoryOptions o;
  o.path = test::scratch_dir(name) / "history.db";
  o.clock = [] { return 1800000000.5; };
  History h(o);
  for (int i = 0; i < 4; ++i) {
    Fix f = fix("T1", kT0 + i, Vec3(2.0 * i, 1.0 / 3.0, 1.5));
    if (i == 2) f.residual = std::numeric_limits<double>::quiet_NaN();
    h.push(f, i);
  }
  h.push(fix("T2", kT0 + 0.5, Vec3(10.0, 2.0, 0.0)), 0);
  h.flush();
  return o.path;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}

std::string export_text(const std::filesystem::path& db, const ExportFilter& filter, ExportFormat format,
                        ExportSummary* summary = nullptr) {
  const HistoryReader reader(db);
  std::ostringstream out;
  const auto s = export_history(reader, filter, format, out);
  if (summary) *summary = s;
  return out.str();
}

std::string error_of(const std::filesystem::path& p) {
  try {
    HistoryReader r(p);
  } catch (const HistoryError& e) {
    return e.what();
  }
  return "no error";
}

void sql(const std::filesystem::path& p, const char* text) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(p.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, text, nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

// Zones as the site config gives them (the form `rtls history export --config` reads).
std::vector<Zone> zones_of(const std::string& yaml_zones) {
  return parse_config("site: {zones: " + yaml_zones + "}\nanchors: [{id: A1, position: [0, 0, 0]}]\n",
                      "site.yaml", ".")
      .site.zones;
}

TEST(HistoryExport, CsvHasEveryStoredColumnExactly) {
  const auto db = write_history("export_csv");
  ExportSummary sum;
  auto rows = csv_rows(export_text(db, {}, ExportFormat::kCsv, &sum));
  EXPECT_EQ(sum.read, 5u);
  EXPECT_EQ(sum.written, 5u);
  EXPECT_EQ(sum.tags, 2u);
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], csv_rows(std::string(export_csv_header()))[0]);
  EXPECT_EQ(rows[0].size(), 22u);
  // Tag by tag, then in time order: T1's four fixes, then T2's.
  const std::vector<std::string> second = {"1797573601",
                                           "T1",
                                           "2",
                                           "0.3333333333333333",
                                           "1.5",
                                           "0.04",
                                           "0.01",
                                           "0",
                                           "0.09",
                                           "0",
                                           "0.25",
                                           "ekf",
                                           "4",
                                           "0.125",
                                           "gated|nlos",
                                           "2",
                                           "A1;A2",
                                           "1",
                                           "",
                                           "0.5",
                                           "2026-12-18T06:00:01.000000Z",
                                           "1800000000.5"};
  ASSERT_EQ(rows[2].size(), second.size());
  // The fix JSON's radius: 2.4477 · √λmax of the xy block, here ≈ 0.74.
  EXPECT_EQ(std::stod(rows[2][18]), radius95(fix("T1", 0, Vec3::Zero()).cov));
  EXPECT_NEAR(std::stod(rows[2][18]), 2.4477 * std::sqrt(0.065 + std::sqrt(0.000625 + 0.0001)), 1e-15);
  rows[2][18].clear();
  EXPECT_EQ(rows[2], second);
  EXPECT_EQ(rows[3][13], "nan");
  EXPECT_EQ(rows[5][1], "T2");
  EXPECT_EQ(rows[5][0], "1797573600.5");
  EXPECT_EQ(rows[5][20], "2026-12-18T06:00:00.500000Z");
}

TEST(HistoryExport, CsvReadsBackAsAFixesFile) {
  const auto db = write_history("export_csv_fixes");
  const auto path = test::scratch_dir("export_csv_fixes_out") / "fixes.csv";
  std::ofstream(path) << export_text(db, {}, ExportFormat::kCsv);
  io::Diagnostics diag;
  const auto fixes = io::read_fixes(path, diag);
  ASSERT_EQ(fixes.size(), 5u);
  EXPECT_TRUE(diag.empty());
  const Fix want = fix("T1", kT0 + 1, Vec3(2.0, 1.0 / 3.0, 1.5));
  EXPECT_EQ(fixes[1].t, want.t);
  EXPECT_EQ(fixes[1].p, want.p);
  EXPECT_EQ(fixes[1].cov, want.cov);
  EXPECT_EQ(fixes[1].flags, want.flags);
  EXPECT_EQ(fixes[1].anchors, want.anchors);
  EXPECT_TRUE(std::isnan(fixes[2].residual));
}

TEST(HistoryExport, GeoJsonIsOnePointFeaturePerFixInTheLocalFrame) {
  const auto db = write_history("export_geojson");
  const auto j = nlohmann::json::parse(export_text(db, {}, ExportFormat::kGeoJson));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_EQ(j["crs"], nlohmann::json::parse(R"({"type":"name","properties":{"name":"local"}})"));
  ASSERT_EQ(j["features"].size(), 5u);
  const auto& f = j["features"][1];
  EXPECT_EQ(f["type"], "Feature");
  EXPECT_EQ(f["geometry"]["type"], "Point");
  EXPECT_EQ(f["geometry"]["coordinates"], nlohmann::json::array({2.0, 1.0 / 3.0, 1.5}));
  const auto& p = f["properties"];
  EXPECT_EQ(p["tag"], "T1");
  EXPECT_EQ(p["t"].get<double>(), kT0 + 1);
  EXPECT_EQ(p["time"], "2026-12-18T06:00:01.000000Z");
  EXPECT_EQ(p["floor"], 1);
  EXPECT_EQ(p["sigma_z"].get<double>(), 0.5);
  EXPECT_EQ(p["radius"].get<double>(), radius95(fix("T1", 0, Vec3::Zero()).cov));
  EXPECT_EQ(p["cov"], nlohmann::json::array({0.04, 0.01, 0.0, 0.09, 0.0, 0.25}));
  EXPECT_EQ(p["method"], "ekf");
  EXPECT_EQ(p["flags"], "gated|nlos");
  EXPECT_EQ(p["n_meas"], 4);
  EXPECT_EQ(p["anchors"], nlohmann::json::array({"A1", "A2"}));
  EXPECT_EQ(p["stored"].get<double>(), 1800000000.5);
  EXPECT_TRUE(j["features"][2]["properties"]["residual"].is_null());
  EXPECT_EQ(j["features"][4]["properties"]["tag"], "T2");
}

TEST(HistoryExport, AFixWithoutAPositionHasANullGeometry) {
  HistoryOptions o;
  o.path = test::scratch_dir("export_null_geometry") / "history.db";
  {
    History h(o);
    h.push(fix("T1", kT0, Vec3(kNaN, kNaN, kNaN)), -1);
    h.push(fix("T1", kT0 + 1, Vec3(1.0, 2.0, kNaN)), -1);
  }
  const auto j = nlohmann::json::parse(export_text(o.path, {}, ExportFormat::kGeoJson));
  ASSERT_EQ(j["features"].size(), 2u);
  EXPECT_TRUE(j["features"][0]["geometry"].is_null());
  EXPECT_EQ(j["features"][1]["geometry"]["coordinates"], nlohmann::json::array({1.0, 2.0}));
}

TEST(HistoryExport, FiltersByInclusiveTimeRangeTagsAndZones) {
  const auto db = write_history("export_filters");
  auto times = [&](const ExportFilter& f) {
    std::vector<std::string> out;
    const auto rows = csv_rows(export_text(db, f, ExportFormat::kCsv));
    for (size_t i = 1; i < rows.size(); ++i) out.push_back(rows[i][1] + "@" + rows[i][0]);
    return out;
  };
  ExportFilter range;
  range.from = kT0 + 0.5;
  range.to = kT0 + 2;
  EXPECT_EQ(times(range), (std::vector<std::string>{"T1@1797573601", "T1@1797573602", "T2@1797573600.5"}));
  ExportFilter tags;
  tags.tags = {"T2", "nobody", "T2"};
  EXPECT_EQ(times(tags), (std::vector<std::string>{"T2@1797573600.5"}));
  ExportFilter zone;
  const auto zones = zones_of(
      "[{name: dock, min: [0, 0, 0], max: [5, 5, 3]}, "
      "{name: office, min: [9, 1, -1], max: [11, 3, 1]}]");
  zone.zones = {zones[0]};
  EXPECT_EQ(times(zone), (std::vector<std::string>{"T1@1797573600", "T1@1797573601", "T1@1797573602"}));
  zone.zones = zones;
  zone.tags = {"T2"};
  EXPECT_EQ(times(zone), (std::vector<std::string>{"T2@1797573600.5"}));
}

TEST(HistoryExport, AnEmptyResultIsStillAValidFile) {
  const auto db = write_history("export_empty");
  ExportFilter none;
  none.from = kT0 + 100;
  ExportSummary sum;
  EXPECT_EQ(export_text(db, none, ExportFormat::kCsv, &sum), std::string(export_csv_header()) + "\n");
  EXPECT_EQ(sum.written, 0u);
  const auto j = nlohmann::json::parse(export_text(db, none, ExportFormat::kGeoJson, &sum));
  EXPECT_EQ(j["features"], nlohmann::json::array());
  ExportFilter outside;
  outside.zones = zones_of("[{name: roof, min: [0, 0, 50], max: [1, 1, 51]}]");
  export_text(db, outside, ExportFormat::kCsv, &sum);
  EXPECT_EQ(sum.read, 5u);
  EXPECT_EQ(sum.written, 0u);
  EXPECT_EQ(sum.tags, 0u);
}

TEST(HistoryExport, ReadsBesideAWriterWithoutBlockingIt) {
  HistoryOptions o;
  o.path = test::scratch_dir("export_beside_writer") / "history.db";
  o.flush_interval = 0.01;
  History h(o);
  h.push(fix("T1", kT0, Vec3(1, 2, 3)), 0);
  h.flush();
  const HistoryReader reader(o.path);
  uint64_t committed_inside = 0;
  // The writer commits while the reader is in the middle of its read transaction.
  reader.for_each("T1", -INFINITY, INFINITY, [&](const StoredFix&) {
    h.push(fix("T1", kT0 + 1, Vec3(1, 2, 3)), 0);
    h.flush();
    committed_inside = h.counters().committed;
  });
  EXPECT_EQ(committed_inside, 2u);
  EXPECT_EQ(h.counters().errors, 0u);
  EXPECT_EQ(reader.for_each("T1", -INFINITY, INFINITY, [](const StoredFix&) {}), 2u);
  EXPECT_EQ(reader.tags(), std::vector<std::string>{"T1"});
}

// An export as root beside a stopped service: the -wal and -shm files SQLite makes must stay
// usable by the service's own user.
TEST(HistoryExport, SideFilesItCreatesTakeTheHistorysOwner) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to give the history another owner";
  const auto db = write_history("export_side_files");
  const std::string wal = db.string() + "-wal", shm = db.string() + "-shm";
  ASSERT_FALSE(std::filesystem::exists(wal));  // History's last close checkpoints and removes them
  ASSERT_EQ(::chown(db.c_str(), 4321, 4322), 0);
  ASSERT_EQ(::chmod(db.c_str(), 0640), 0);
  {
    const HistoryReader reader(db);
    EXPECT_EQ(reader.tags(), (std::vector<std::string>{"T1", "T2"}));
  }
  for (const auto& side : {wal, shm}) {
    struct stat st {};
    ASSERT_EQ(::stat(side.c_str(), &st), 0) << side;
    EXPECT_EQ(st.st_uid, 4321u) << side;
    EXPECT_EQ(st.st_gid, 4322u) << side;
    EXPECT_EQ(st.st_mode & 0777, 0640u) << side;
  }
}

TEST(HistoryExport, NamesFilesThatAreNotAHistory) {
  const auto dir = test::scratch_dir("export_errors");
  EXPECT_EQ(error_of(dir / "missing.db"), (dir / "missing.db").string() + ": no such file");
  EXPECT_FALSE(std::filesystem::exists(dir / "missing.db"));  // read-only: never created
  EXPECT_EQ(error_of(dir), dir.string() + ": is a directory, not a history file");
  std::ofstream(dir / "garbage.db") << std::string(4096, 'x');
  EXPECT_EQ(error_of(dir / "garbage.db"), (dir / "garbage.db").string() + ": file is not a database");
  sql(dir / "other.db", "CREATE TABLE things(a)");
  EXPECT_EQ(error_of(dir / "other.db"),
            (dir / "other.db").string() + ": not an rtls history (no table 'fixes')");
  sql(dir / "odd.db", "CREATE TABLE fixes(tag, t)");
  EXPECT_EQ(error_of(dir / "odd.db"), (dir / "odd.db").string() + ": not an rtls history: no such column: x");
  sql(dir / "newer.db", "CREATE TABLE fixes(tag); PRAGMA user_version=2");
  EXPECT_EQ(error_of(dir / "newer.db"),
            (dir / "newer.db").string() + ": schema version 2 is newer than this build's (1)");
}

TEST(HistoryExport, PathsWithUriCharactersOpen) {
  HistoryOptions o;
  o.path = test::scratch_dir("export_uri") / "a?b#c%d.db";
  {
    History h(o);
    h.push(fix("T1", kT0, Vec3(1, 2, 3)), 0);
  }
  const HistoryReader reader(o.path);
  EXPECT_EQ(reader.tags(), std::vector<std::string>{"T1"});
}

TEST(HistoryExportTime, ParsesSecondsAndIso8601Exactly) {
  EXPECT_EQ(parse_time("0"), 0.0);
  EXPECT_EQ(parse_time("1797573600.25"), kT0 + 0.25);
  EXPECT_EQ(parse_time("-1.5"), -1.5);
  EXPECT_EQ(parse_time("1970-01-01T00:00:00Z"), 0.0);
  EXPECT_EQ(parse_time("2026-12-18T06:00:00Z"), kT0);
  EXPECT_EQ(parse_time("2026-12-18t06:00:00z"), kT0);
  EXPECT_EQ(parse_time("2026-12-18T06:00Z"), kT0);
  EXPECT_EQ(parse_time("2026-12-18T06:00:00.25Z"), kT0 + 0.25);
  EXPECT_EQ(parse_time("2026-12-18T06:00:00,5Z"), kT0 + 0.5);
  EXPECT_EQ(parse_time("2026-12-18T07:00:00+01:00"), kT0);
  EXPECT_EQ(parse_time("2026-12-18T01:30:00-0430"), kT0);
  EXPECT_EQ(parse_time("2026-12-18"), kT0 - 6 * 3600);
  EXPECT_EQ(parse_time("2000-02-29T12:00:00Z"), 951825600.0);
  EXPECT_EQ(parse_time("1969-12-31T23:59:59Z"), -1.0);
  EXPECT_EQ(parse_time("2025-12-14T00:00:00Z"), 1765670400.0);
}

TEST(HistoryExportTime, RefusesBadTimesByName) {
  auto why = [](std::string_view text) {
    try {
      parse_time(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string tail = " (expected seconds or ISO 8601 UTC like 2026-12-18T06:00:00Z)";
  EXPECT_EQ(
      why("2026-12-18T06:00:00"),
      "'2026-12-18T06:00:00': no time zone: add Z for UTC (local time would depend on the machine)" + tail);
  EXPECT_EQ(why("2026-02-29"), "'2026-02-29': 2026-02 has no day 29" + tail);
  EXPECT_EQ(why("2026-13-01"), "'2026-13-01': month 13 is out of range 1–12" + tail);
  EXPECT_EQ(why("2026-12-18T24:00:00Z"), "'2026-12-18T24:00:00Z': hour 24 is out of range 0–23" + tail);
  EXPECT_EQ(why("2026-12-31T23:59:60Z"), "'2026-12-31T23:59:60Z': a leap second has no Unix time" + tail);
  EXPECT_EQ(why("2026-12-18T06:00:00Zx"),
            "'2026-12-18T06:00:00Zx': unexpected text after the time zone" + tail);
  EXPECT_EQ(why("yesterday"), "'yesterday': bad year" + tail);
  EXPECT_EQ(why(""), "'': empty time" + tail);
  EXPECT_EQ(why("inf"), "'inf': not a finite time" + tail);
  EXPECT_EQ(why("2026-12-18T06:00:00.Z"), "'2026-12-18T06:00:00.Z': no digits after the decimal sign" + tail);
}

TEST(HistoryExportTime, FormatsUtcWithMicroseconds) {
  EXPECT_EQ(format_utc(0.0), "1970-01-01T00:00:00.000000Z");
  EXPECT_EQ(format_utc(kT0 + 0.25), "2026-12-18T06:00:00.250000Z");
  EXPECT_EQ(format_utc(-0.5), "1969-12-31T23:59:59.500000Z");
  EXPECT_EQ(format_utc(0.9999996), "1970-01-01T00:00:01.000000Z");
  EXPECT_EQ(format_utc(951825600.0), "2000-02-29T12:00:00.000000Z");
  EXPECT_EQ(format_utc(253402300799.0), "9999-12-31T23:59:59.000000Z");
  EXPECT_EQ(format_utc(253402300800.0), "");
  EXPECT_EQ(format_utc(kNaN), "");
  EXPECT_EQ(parse_time(format_utc(kT0 + 12.5)), kT0 + 12.5);
}

}  // namespace
}  // namespace rtls::serve
