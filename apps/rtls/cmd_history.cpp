// rtls history export: the fixes of a server's SQLite history as CSV or GeoJSON, filtered by time,
// tag and zone (docs/server.md §Exporting the history). It opens the database read-only, so it can
// run beside the server that writes it.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <tuple>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/serve/config.hpp"
#include "rtls/serve/history_export.hpp"

namespace rtls::cli {
namespace {

struct ExportArgs {
  std::string db, config, out, format = "csv", from, to;
  std::vector<std::string> tags, zones;
};

constexpr std::string_view kCommand = "rtls history export";

int fail(const std::string& message) {
  std::cerr << fmt::format("{}: error: {}\n", kCommand, message);
  return 2;
}

std::string known_zones(const serve::Site& site) {
  if (site.zones.empty()) return "the config has no zones";
  std::string names;
  for (const auto& z : site.zones) names += (names.empty() ? "" : ", ") + z.name;
  return "known zones: " + names;
}

int run(const ExportArgs& a) {
  serve::ExportFilter filter;
  for (const auto& [option, text, value] :
       {std::tuple{"--from", &a.from, &filter.from}, {"--to", &a.to, &filter.to}}) {
    if (text->empty()) continue;
    try {
      *value = serve::parse_time(*text);
    } catch (const std::invalid_argument& e) {
      return fail(fmt::format("{} {}", option, e.what()));
    }
  }
  if (filter.from > filter.to) return fail(fmt::format("--from {} is after --to {}", a.from, a.to));
  filter.tags = a.tags;

  std::string db = a.db;
  if (!a.config.empty()) {
    serve::ServerConfig config;
    try {
      config = serve::load_config(a.config);
    } catch (const serve::ConfigError& e) {
      return fail(e.what());
    }
    for (const auto& name : a.zones) {
      const auto& zones = config.site.zones;
      const auto it =
          std::find_if(zones.begin(), zones.end(), [&](const serve::Zone& z) { return z.name == name; });
      if (it == zones.end())
        return fail(fmt::format("unknown zone '{}' in {} ({})", name, a.config, known_zones(config.site)));
      filter.zones.push_back(*it);
    }
    if (db.empty() && config.history) db = config.history_options.path.string();
  } else if (!a.zones.empty()) {
    return fail("--zone needs --config FILE: the zones are the site's");
  }
  if (db.empty())
    return fail(a.config.empty()
                    ? "give --db FILE (or --config FILE with a history.path)"
                    : fmt::format("{} has no history (history.path: none); give --db FILE", a.config));

  const auto format = a.format == "csv" ? serve::ExportFormat::kCsv : serve::ExportFormat::kGeoJson;
  serve::ExportSummary sum;
  try {
    const serve::HistoryReader reader(db);
    Output out(a.out);
    sum = serve::export_history(reader, filter, format, out.stream());
    if (!out.stream()) return fail(fmt::format("writing {} failed", a.out.empty() ? "stdout" : a.out));
  } catch (const serve::HistoryError& e) {
    return fail(e.what());
  }
  if (sum.written == 0) {
    // An export that matched nothing must not look like success to a script (as solve and track).
    std::cerr << fmt::format("{}: error: no fix matched ({} read from {} after the time and tag filters{})\n",
                             kCommand, sum.read, db, filter.zones.empty() ? "" : ", none inside the zones");
    return 3;
  }
  std::cerr << fmt::format("{}: {} fixes of {} tags from {}\n", kCommand, sum.written, sum.tags, db);
  return 0;
}

}  // namespace

void register_history(CLI::App& app) {
  auto* history = app.add_subcommand("history", "Read the SQLite history of rtls serve");
  history->require_subcommand(1);
  auto a = std::make_shared<ExportArgs>();
  auto* s = history->add_subcommand(
      "export", "Write stored fixes as CSV or GeoJSON (read-only: safe beside a running server)");
  s->add_option("--db", a->db, "History database (default: the history.path of --config)");
  s->add_option("--config", a->config, "Site configuration: its zones and its history.path");
  s->add_option("--format", a->format, "csv (the fixes format plus floor, radius, sigma_z, time) or geojson")
      ->check(CLI::IsMember({"csv", "geojson"}));
  s->add_option("--from", a->from, "Earliest t: seconds or ISO 8601 UTC (2026-12-18T06:00:00Z)");
  s->add_option("--to", a->to, "Latest t, inclusive: seconds or ISO 8601 UTC");
  s->add_option("--tag", a->tags, "Only this tag (repeat for several)");
  s->add_option("--zone", a->zones, "Only fixes inside this zone of --config (repeat: inside any)");
  s->add_option("--out", a->out, "Output file (default: stdout)");
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
