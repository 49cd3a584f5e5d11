// rtls report: plots one or more estimate tracks against the truth (gnuplot PNGs + one HTML page with
// the metrics table), e.g. the fixes of several methods side by side.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/track_io.hpp"
#include "rtls/report/gnuplot.hpp"
#include "rtls/report/report.hpp"
#include "rtls/sim/scenario.hpp"

namespace rtls::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> estimates, labels;
  std::string truth, anchors, out, title, scenario;
  std::vector<double> floors;
  double offset = 0.0, max_gap = 0.5;
  int dims = 0;
  bool strict = false;
};

int run(const ReportArgs& a) {
  io::Diagnostics diag = make_diagnostics(a.strict);
  report::ReportInput in;
  in.title = a.title.empty() ? std::filesystem::path(a.out).filename().string() : a.title;
  if (in.title.empty()) in.title = "uwb-rtls report";
  if (!a.labels.empty() && a.labels.size() != a.estimates.size()) {
    std::cerr << "rtls report: give one --label per --estimate\n";
    return 2;
  }
  for (size_t i = 0; i < a.estimates.size(); ++i)
    in.estimates.push_back(
        {a.labels.empty() ? std::filesystem::path(a.estimates[i]).filename().string() : a.labels[i],
         io::read_track(a.estimates[i], diag)});
  in.truth = io::read_track(a.truth, diag);
  if (!a.anchors.empty()) in.anchors = io::read_anchors(a.anchors, diag);
  in.floors = a.floors;
  if (!a.scenario.empty()) {
    try {
      const auto s = sim::load_scenario(a.scenario);
      in.floors.insert(in.floors.end(), s.site.floors.begin(), s.site.floors.end());
    } catch (const sim::ScenarioError& e) {
      std::cerr << "rtls report: " << e.what() << "\n";
      return 1;
    }
  }
  in.options.match.time_offset = a.offset;
  in.options.match.max_gap = a.max_gap;
  in.options.dims = a.dims == 2 ? eval::Dims::k2d : a.dims == 3 ? eval::Dims::k3d : eval::Dims::kAuto;
  try {
    const auto r = report::write_report(in, a.out);
    for (size_t k = 0; k < r.reports.size(); ++k) {
      const auto& s = r.reports[k].pooled;
      fmt::print("{:<28} n {:>6}  rmse {:.3f}  median {:.3f}  p95 {:.3f}  max {:.3f} m\n",
                 in.estimates[k].label, s.n, s.rmse_3d, s.median_3d, s.p95_3d, s.max_3d);
    }
    std::cerr << fmt::format("rtls report: wrote {} and {} images\n", r.html.string(), r.images.size());
  } catch (const report::ReportError& e) {
    std::cerr << "rtls report: error: " << e.what() << "\n";
    return 1;
  }
  if (!diag.empty()) std::cerr << "rtls report: " << diag.summary() << "\n";
  return 0;
}

}  // namespace

void register_report(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* s = app.add_subcommand("report", "Plot estimates against truth: PNG images and an HTML page");
  s->add_option("--estimate", a->estimates, "Fixes or track CSV (repeat to compare several)")->required();
  s->add_option("--label", a->labels, "Legend label of each --estimate, in order (default: file name)");
  s->add_option("--truth", a->truth, "Truth CSV t,x,y,z[,tag]")->required();
  s->add_option("--anchors", a->anchors, "Anchors CSV, drawn in the top view");
  s->add_option("--out", a->out, "Output folder")->required();
  s->add_option("--title", a->title, "Page and plot title (default: the output folder's name)");
  s->add_option("--floors", a->floors, "Floor heights to mark in the height plot, m")->delimiter(',');
  s->add_option("--scenario", a->scenario,
                "Scenario YAML whose site floors are marked (e.g. DIR/scenario.yaml)");
  s->add_option("--offset", a->offset, "Seconds added to estimate times before matching");
  s->add_option("--max-gap", a->max_gap, "Truth samples further apart than this are a gap, s");
  s->add_option("--dims", a->dims, "2 or 3, as rtls eval (default: 2 when estimates have no z)")
      ->check(CLI::IsMember({2, 3}));
  s->add_flag("--strict", a->strict, "Stop at the first bad record");
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
