// rtls simulate: runs a scenario (built-in name or YAML file) and writes anchors.csv (as surveyed),
// anchors_true.csv (where they are), the measurement
// files of its scheme, inter_anchor.csv, diagnostics.csv, truth.csv and a copy of the scenario to a
// folder, in exactly the formats rtls solve / eval read (docs/formats.md, docs/simulation.md).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/eval/track.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/inter_anchor_io.hpp"
#include "rtls/io/measurements_io.hpp"
#include "rtls/io/records.hpp"
#include "rtls/io/rx_diagnostics_io.hpp"
#include "rtls/io/track_io.hpp"
#include "rtls/sim/simulate.hpp"

namespace rtls::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateArgs {
  std::string scenario, out;
  uint64_t seed = 0;
  bool seed_given = false;
  double duration = 0.0;
  bool list = false, quiet = false;
};

/// Where built-in scenarios live: $RTLS_SCENARIOS, the install location next to the binary, the
/// source tree this binary was built from.
std::vector<fs::path> scenario_dirs() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("RTLS_SCENARIOS")) dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "uwb-rtls" / "scenarios");
  dirs.push_back(fs::path(RTLS_SOURCE_DIR) / "scenarios");
  return dirs;
}

std::vector<io::MeasRecord> to_records(const std::vector<Epoch>& epochs) {
  std::vector<io::MeasRecord> out;
  for (const Epoch& e : epochs)
    for_each_kind(e, [&](const auto& list) {
      for (const auto& m : list) out.push_back({e.t, e.tag, m, 0});
    });
  return out;
}

std::ofstream open_out(const fs::path& p) {
  std::ofstream f(p);
  if (!f) throw std::runtime_error(fmt::format("{}: cannot write", p.string()));
  return f;
}

int list_scenarios(const std::vector<fs::path>& dirs) {
  for (const auto& name : sim::builtin_scenarios()) {
    try {
      const auto s = sim::load_scenario(sim::resolve_scenario(name, dirs));
      fmt::print("{:<20} {}\n", name, s.description);
    } catch (const sim::ScenarioError& e) {
      fmt::print("{:<20} (not found: {})\n", name, e.what());
    }
  }
  return 0;
}

// A progress bar only where someone watches it: on a terminal, or on any stderr for long runs.
std::function<void(double)> progress_bar(const SimulateArgs& a, double duration) {
  if (a.quiet || !(isatty(STDERR_FILENO) || duration >= 600.0)) return {};
  return progress_printer("");
}

// Every output file of a run; returns their names in the order written.
std::vector<std::string> write_outputs(const fs::path& dir, const sim::Scenario& s, const sim::SimOutput& r,
                                       const std::vector<io::MeasRecord>& records,
                                       const io::RecordCounts& counts) {
  fs::create_directories(dir);
  std::vector<std::string> written;
  auto write = [&](const char* name, auto&& fill) {
    auto f = open_out(dir / name);
    fill(f);
    written.push_back(name);
  };
  write("anchors.csv", [&](std::ostream& f) { io::write_anchors(f, r.anchors); });
  // anchors.csv is what a site's survey would give (survey_error included); this is where they are.
  write("anchors_true.csv", [&](std::ostream& f) { io::write_anchors(f, r.true_anchors); });
  if (counts.ranges > 0 || s.scheme.kind == sim::SchemeKind::kTwr)
    write("ranges.csv", [&](std::ostream& f) { io::write_ranges(f, records, r.anchors); });
  if (counts.tdoas > 0 || s.scheme.kind == sim::SchemeKind::kTdoa)
    write("tdoa.csv", [&](std::ostream& f) { io::write_tdoas(f, records, r.anchors); });
  if (counts.aoas > 0 || s.scheme.kind == sim::SchemeKind::kAoa)
    write("aoa.csv", [&](std::ostream& f) { io::write_aoas(f, records, r.anchors); });
  if (counts.heights > 0) write("heights.csv", [&](std::ostream& f) { io::write_heights(f, records); });
  if (!r.inter_anchor.empty())
    write("inter_anchor.csv", [&](std::ostream& f) { io::write_inter_anchor(f, r.inter_anchor); });
  if (!r.inter_anchor_diagnostics.empty())
    write("inter_anchor_diagnostics.csv",
          [&](std::ostream& f) { io::write_rx_diagnostics(f, r.inter_anchor_diagnostics); });
  write("diagnostics.csv", [&](std::ostream& f) { io::write_rx_diagnostics(f, r.diagnostics); });
  write("truth.csv", [&](std::ostream& f) {
    std::vector<eval::TrackPoint> truth;
    truth.reserve(r.truth.size());
    for (const auto& p : r.truth) truth.push_back({p.t, p.tag, p.p});
    io::write_track(f, truth);
  });
  write("scenario.yaml", [&](std::ostream& f) { f << s.yaml; });
  return written;
}

int run(const SimulateArgs& a) {
  const auto dirs = scenario_dirs();
  if (a.list) return list_scenarios(dirs);
  if (a.scenario.empty() || a.out.empty()) {
    std::cerr << "rtls simulate: --scenario and --out are required (or --list)\n";
    return 2;
  }
  sim::Scenario s;
  try {
    s = sim::load_scenario(sim::resolve_scenario(a.scenario, dirs));
  } catch (const sim::ScenarioError& e) {
    std::cerr << "rtls simulate: " << e.what() << "\n";
    return 1;
  }
  sim::SimOptions o;
  o.seed = a.seed_given ? a.seed : s.seed;
  o.duration = a.duration;
  const double duration = a.duration > 0 ? a.duration : s.duration;
  o.progress = progress_bar(a, duration);
  const sim::SimOutput r = sim::simulate(s, o);
  const auto records = to_records(r.epochs);
  const auto counts = io::count_records(records);
  const fs::path dir(a.out);
  const std::vector<std::string> written = write_outputs(dir, s, r, records, counts);
  std::cerr << fmt::format(
      "rtls simulate: {} (seed {}, {} s): {} epochs of {} scheduled ({} collided, {} empty), {} ranges, {} "
      "tdoas, "
      "{} aoas, {} heights, {} inter-anchor ranges; {} receptions lost, {} too weak; wrote {} to {}\n",
      s.name, o.seed, duration, r.epochs.size(), r.counts.scheduled, r.counts.collided, r.counts.empty,
      counts.ranges, counts.tdoas, counts.aoas, counts.heights, r.inter_anchor.size(), r.counts.lost_packets,
      r.counts.lost_weak, fmt::join(written, ", "), dir.string());
  return 0;
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  auto* s =
      app.add_subcommand("simulate", "Simulate a scenario and write measurement files like a real site");
  s->add_option("--scenario", a->scenario, "Built-in scenario name (see --list) or a YAML file");
  s->add_option("--out", a->out, "Output folder");
  s->add_option("--seed", a->seed, "Random seed (default: the scenario's)")->each([a](const std::string&) {
    a->seed_given = true;
  });
  s->add_option("--duration", a->duration, "Simulated seconds (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  s->add_flag("--list", a->list, "List the built-in scenarios");
  s->add_flag("--quiet", a->quiet, "No progress bar");
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
