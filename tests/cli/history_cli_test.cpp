// rtls history export end to end: a history written by the real History class (and one by a real
// `rtls serve` replay), exported by the built binary, read back.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "cli/cli_support.hpp"
#include "rtls/serve/fix_json.hpp"
#include "rtls/serve/history.hpp"

namespace rtls::test {
namespace {

constexpr double kT0 = 1797573600.0;  // 2026-12-18T06:00:00Z

// T1 at x = 0, 1, …, 5 one second apart; T2 at x = 10 half a second in.
std::filesystem::path write_history(const std::string& name) {
  serve::HistoryOptions o;
  o.path = scratch_dir(name) / "history.db";
  o.clock = [] { return 1800000000.0; };
  serve::History h(o);
  for (int i = 0; i < 6; ++i) {
    Fix f;
    f.tag = "T1";
    f.t = kT0 + i;
    f.p = Vec3(i, 1.0, 1.5);
    f.cov = Mat3::Identity() * 0.01;
    h.push(f, 0);
  }
  Fix f;
  f.tag = "T2";
  f.t = kT0 + 0.5;
  f.p = Vec3(10.0, 1.0, 1.5);
  f.cov = Mat3::Identity() * 0.04;
  h.push(f, 1);
  h.flush();
  return o.path;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// The first two columns (t, tag) of every data row.
std::vector<std::string> keys(const std::string& csv) {
  std::vector<std::string> out;
  const auto all = lines(csv);
  for (size_t i = 1; i < all.size(); ++i) {
    const auto comma = all[i].find(',', all[i].find(',') + 1);
    out.push_back(all[i].substr(0, comma));
  }
  return out;
}

std::string site_config(const std::string& name, const std::filesystem::path& db) {
  return write_file(name,
                    "site:\n  zones: [{name: dock, min: [0, 0, 0], max: [2, 5, 3]}, "
                    "{name: office, min: [9, 0, 0], max: [11, 5, 3]}]\n"
                    "anchors: [{id: A1, position: [0, 0, 3]}, {id: A2, position: [12, 5, 3]}]\n"
                    "history: {path: " +
                        db.string() + "}\n")
      .string();
}

TEST(HistoryCli, ExportsCsvFilteredByTagAndTime) {
  const auto db = write_history("history-cli-csv");
  const auto out = scratch_dir("history-cli-csv-out") / "fixes.csv";
  const auto r = run_rtls("history export --db " + db.string() +
                              " --tag T1 --from 2026-12-18T06:00:01Z --to 1797573603.5 --out " + out.string(),
                          "history-csv");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "rtls history export: 3 fixes of 1 tags from " + db.string() + "\n");
  const auto text = slurp(out);
  EXPECT_EQ(
      lines(text)[0],
      "t,tag,x,y,z,cxx,cxy,cxz,cyy,cyz,czz,method,n_meas,residual,flags,iterations,anchors,floor,radius,"
      "sigma_z,time,stored");
  // The radius is the fix JSON's (2.4477 · 0.1 m here), with every digit of the double.
  const std::string row = lines(text)[1];
  const std::string head = "1797573601,T1,1,1,1.5,0.01,0,0,0.01,0,0.01,gn,0,nan,,0,,0,";
  const std::string tail = ",0.1,2026-12-18T06:00:01.000000Z,1800000000";
  ASSERT_EQ(row.substr(0, head.size()), head);
  ASSERT_EQ(row.substr(row.size() - tail.size()), tail);
  EXPECT_EQ(std::stod(row.substr(head.size(), row.size() - head.size() - tail.size())),
            serve::radius95(Mat3::Identity() * 0.01));
  EXPECT_EQ(keys(text), (std::vector<std::string>{"1797573601,T1", "1797573602,T1", "1797573603,T1"}));
}

TEST(HistoryCli, ExportsGeoJsonToStdout) {
  const auto db = write_history("history-cli-geojson");
  const auto r = run_rtls("history export --db " + db.string() + " --format geojson --tag T2 --tag T1",
                          "history-geojson");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["crs"]["properties"]["name"], "local");
  ASSERT_EQ(j["features"].size(), 7u);
  EXPECT_EQ(j["features"][0]["properties"]["tag"], "T1");
  EXPECT_EQ(j["features"][6]["properties"]["tag"], "T2");
  EXPECT_EQ(j["features"][6]["properties"]["time"], "2026-12-18T06:00:00.500000Z");
  EXPECT_EQ(j["features"][6]["properties"]["floor"], 1);
  EXPECT_EQ(j["features"][6]["properties"]["sigma_z"].get<double>(), 0.2);
  EXPECT_EQ(j["features"][6]["geometry"]["coordinates"], nlohmann::json::array({10.0, 1.0, 1.5}));
}

TEST(HistoryCli, ZonesComeFromTheConfigAndSoDoesTheDatabase) {
  const auto db = write_history("history-cli-zone");
  const auto cfg = site_config("history-zone.yaml", db);
  const auto dock = run_rtls("history export --config " + cfg + " --zone dock", "history-zone");
  EXPECT_EQ(dock.exit_code, 0) << dock.err;
  EXPECT_EQ(keys(dock.out), (std::vector<std::string>{"1797573600,T1", "1797573601,T1", "1797573602,T1"}));
  const auto both = run_rtls(
      "history export --config " + cfg + " --zone office --zone dock --from 1797573600.5", "history-zones");
  EXPECT_EQ(both.exit_code, 0) << both.err;
  EXPECT_EQ(keys(both.out), (std::vector<std::string>{"1797573601,T1", "1797573602,T1", "1797573600.5,T2"}));
}

TEST(HistoryCli, NamesWhatIsWrong) {
  const auto db = write_history("history-cli-errors");
  const auto cfg = site_config("history-errors.yaml", db);
  const std::string head = "rtls history export: error: ";
  auto err = [](const RunResult& r) { return std::to_string(r.exit_code) + " " + r.err; };
  EXPECT_EQ(err(run_rtls("history export --config " + cfg + " --zone roof", "history-e1")),
            "2 " + head + "unknown zone 'roof' in " + cfg + " (known zones: dock, office)\n");
  EXPECT_EQ(err(run_rtls("history export --db " + db.string() + " --zone dock", "history-e2")),
            "2 " + head + "--zone needs --config FILE: the zones are the site's\n");
  const auto missing = (scratch_dir("history-cli-missing") / "none.db").string();
  EXPECT_EQ(err(run_rtls("history export --db " + missing, "history-e3")),
            "2 " + head + missing + ": no such file\n");
  EXPECT_EQ(err(run_rtls("history export --db " + cfg, "history-e4")),
            "2 " + head + cfg + ": file is not a database\n");
  EXPECT_EQ(err(run_rtls("history export --db " + db.string() + " --from 2026-12-18T06:00:00", "history-e5")),
            "2 " + head +
                "--from '2026-12-18T06:00:00': no time zone: add Z for UTC (local time would depend on the "
                "machine) (expected seconds or ISO 8601 UTC like 2026-12-18T06:00:00Z)\n");
  EXPECT_EQ(err(run_rtls("history export --db " + db.string() + " --from 5 --to 4", "history-e6")),
            "2 " + head + "--from 5 is after --to 4\n");
  EXPECT_EQ(err(run_rtls("history export", "history-e7")),
            "2 " + head + "give --db FILE (or --config FILE with a history.path)\n");
}

TEST(HistoryCli, AnExportThatMatchesNothingExitsThree) {
  const auto db = write_history("history-cli-empty");
  const auto r = run_rtls("history export --db " + db.string() + " --tag nobody", "history-empty");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "rtls history export: error: no fix matched (0 read from " + db.string() +
                       " after the time and tag filters)\n");
  EXPECT_EQ(lines(r.out).size(), 1u);  // the header: still a valid, empty CSV
  const auto cfg = site_config("history-empty.yaml", db);
  const auto zone =
      run_rtls("history export --config " + cfg + " --zone office --tag T1", "history-empty-zone");
  EXPECT_EQ(zone.exit_code, 3);
  EXPECT_EQ(zone.err, "rtls history export: error: no fix matched (6 read from " + db.string() +
                          " after the time and tag filters, none inside the zones)\n");
}

TEST(HistoryCli, ExportsWhatAServeReplayStored) {
  const auto data = shared_data() / "bielefeld-twr" / "lab";
  if (!std::filesystem::exists(data / "m2r.ranges.csv")) GTEST_SKIP() << "no shared data";
  const auto db = scratch_dir("history-cli-serve") / "r.db";
  const auto cfg = write_file("history-replay.yaml",
                              "anchors_file: " + (data / "anchors_vicon_fit.csv").string() +
                                  "\npipelines: [{solver: gn, filter: none, dims: 2, height: 0.57}]\n" +
                                  "history: {path: " + db.string() + "}\n");
  const auto serve = run_rtls("serve --config " + cfg.string() + " --listen 127.0.0.1:0 --replay " +
                                  (data / "m2r.ranges.csv").string() + " --speed 0 --exit-when-done",
                              "history-serve");
  ASSERT_EQ(serve.exit_code, 0) << serve.err;
  const auto r = run_rtls("history export --config " + cfg.string(), "history-serve-export");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Every published fix was stored (the replay ends with its history committed): 690 of tag 0.
  EXPECT_NE(serve.out.find("rtls serve: stopped: 690 fixes published"), std::string::npos) << serve.out;
  EXPECT_EQ(r.err, "rtls history export: 690 fixes of 1 tags from " + db.string() + "\n");
  const auto rows = lines(r.out);
  ASSERT_EQ(rows.size(), 691u);
  for (size_t i = 1; i < rows.size(); ++i) ASSERT_EQ(rows[i].substr(rows[i].find(','), 3), ",0,") << rows[i];
}

TEST(HistoryCli, AServerWithALagStoresTheFixesRtlsTrackLagMakes) {
  // The live pipelines and `rtls track --lag` share the lag window: the stored history of a replay
  // with --lag 0.5 scores exactly as the track command's output, and every fix is smoothed.
  const auto data = shared_data() / "bielefeld-twr" / "lab";
  if (!std::filesystem::exists(data / "m2r.ranges.csv")) GTEST_SKIP() << "no shared data";
  const auto dir = scratch_dir("history-cli-lag");
  const auto db = dir / "r.db";
  const auto cfg =
      write_file("history-lag.yaml", "anchors_file: " + (data / "anchors_vicon_fit.csv").string() +
                                         "\npipelines: [{solver: gn, filter: ekf, dims: 2, height: 0.57}]\n" +
                                         "history: {path: " + db.string() + "}\n");
  const auto serve = run_rtls("serve --config " + cfg.string() + " --listen 127.0.0.1:0 --lag 0.5 --replay " +
                                  (data / "m2r.ranges.csv").string() + " --speed 0 --exit-when-done",
                              "history-lag-serve");
  ASSERT_EQ(serve.exit_code, 0) << serve.err;
  EXPECT_NE(serve.out.find("rtls serve: stopped: 690 fixes published"), std::string::npos) << serve.out;
  const auto exported = run_rtls("history export --config " + cfg.string(), "history-lag-export");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  const auto rows = lines(exported.out);
  ASSERT_EQ(rows.size(), 691u);
  for (size_t i = 1; i < rows.size(); ++i) ASSERT_NE(rows[i].find("smoothed"), std::string::npos) << rows[i];
  const auto served = write_file("history-lag-served.csv", exported.out);
  const auto tracked = dir / "tracked.csv";
  const auto track = run_rtls("track --anchors " + (data / "anchors_vicon_fit.csv").string() + " --input " +
                                  (data / "m2r.ranges.csv").string() +
                                  " --dims 2 --height 0.57 --init gn --lag 0.5 --out " + tracked.string(),
                              "history-lag-track");
  ASSERT_EQ(track.exit_code, 0) << track.err;
  auto score = [&](const std::filesystem::path& est) {
    const auto r = run_rtls("eval --estimate " + est.string() + " --truth " +
                                (data / "m2r.vicon.csv").string() + " --dims 2 --json",
                            "history-lag-eval");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const auto a = score(served), b = score(tracked);
  EXPECT_EQ(a["n"], b["n"]);
  EXPECT_NEAR(a["rmse_2d"].get<double>(), b["rmse_2d"].get<double>(), 1e-9);
  EXPECT_LT(a["rmse_2d"].get<double>(), 0.11);
}

}  // namespace
}  // namespace rtls::test
