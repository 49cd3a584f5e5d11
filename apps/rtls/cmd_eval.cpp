// rtls eval: scores estimates against time-matched truth.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/eval/align.hpp"
#include "rtls/eval/evaluate.hpp"
#include "rtls/io/eval_json.hpp"
#include "rtls/io/track_io.hpp"

namespace rtls::cli {
namespace {

struct EvalArgs {
  std::string estimate, truth, tag;
  double offset = 0.0;
  double max_gap = 0.5;
  std::vector<double> lever;
  int dims = 0;
  bool json = false, align = false, strict = false;
};

void print_stats(const std::string& label, const eval::ErrorStats& s) {
  const std::string rmse_3d = std::isnan(s.rmse_3d) ? "-" : fmt::format("{:.4f}", s.rmse_3d);  // 2-D: none
  fmt::print("{:<12} {:>7} {:>9.4f} {:>9} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f}\n", label,
             s.n, s.rmse_2d, rmse_3d, s.mean_3d, s.median_3d, s.p90_3d, s.p95_3d, s.max_3d, s.mrse);
}

int run(const EvalArgs& a) {
  io::Diagnostics diag = make_diagnostics(a.strict);
  auto est = io::read_track(a.estimate, diag);
  io::TrackColumns truth_columns;
  if (!a.lever.empty()) {
    if (a.lever.size() != 3)
      throw std::runtime_error("--lever takes three numbers: x,y,z in the body frame, m");
    truth_columns.lever = Vec3(a.lever[0], a.lever[1], a.lever[2]);
  }
  auto truth = io::read_track(a.truth, diag, truth_columns);
  if (!a.tag.empty()) {
    std::erase_if(est, [&](const eval::TrackPoint& p) { return p.tag != a.tag; });
    const bool tagged = std::any_of(truth.begin(), truth.end(), [](const auto& p) { return !p.tag.empty(); });
    if (tagged) std::erase_if(truth, [&](const eval::TrackPoint& p) { return p.tag != a.tag; });
  }
  eval::EvalOptions o;
  o.match.time_offset = a.offset;
  o.match.max_gap = a.max_gap;
  o.dims = a.dims == 2 ? eval::Dims::k2d : a.dims == 3 ? eval::Dims::k3d : eval::Dims::kAuto;
  const eval::EvalReport report = eval::evaluate(est, truth, o);
  std::optional<eval::AlignedReport> aligned;
  if (a.align) {
    const auto matched = eval::match_to_truth(est, truth, o.match);
    aligned = eval::evaluate_aligned(matched.points, eval::AlignMode::k3d, report.dims);
  }
  if (a.json) {
    nlohmann::json j = io::eval_to_json(report);
    if (aligned) j["aligned"] = io::aligned_to_json(*aligned);
    fmt::print("{}\n", j.dump(2));
  } else {
    fmt::print(
        "{} estimates matched in {}D ({} not scored: {} outside the truth span, {} in truth gaps, "
        "{} without truth, {} non-finite)\n",
        report.counts.matched, report.dims, report.counts.skipped(), report.counts.outside_span,
        report.counts.gap, report.counts.no_truth, report.counts.non_finite);
    fmt::print("{:<12} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "tag", "n", "rmse_2d",
               "rmse_3d", report.dims == 2 ? "mean_2d" : "mean_3d", "median", "p90", "p95", "max", "mrse");
    print_stats("all", report.pooled);
    if (report.tags.size() > 1)
      for (const auto& [tag, s] : report.tags) print_stats(tag.empty() ? "(none)" : tag, s);
    if (aligned) print_stats("aligned", aligned->report.pooled);
    const eval::ConsistencyStats& c = report.consistency;
    if (c.n > 0)
      fmt::print(
          "consistency: {} with a covariance, {:.1f} % inside their 95 % ellipsoid, {:.1f} % inside "
          "their 99 %, mean NEES/dim {:.2f}\n",
          c.n, 100.0 * c.coverage_95, 100.0 * c.coverage_99, c.mean_nees);
    fmt::print("{} errors above {} m, {} of them on fixes without a suspect flag\n", c.large, c.large_error,
               c.large_unflagged);
  }
  if (!diag.empty()) std::cerr << "rtls eval: " << diag.summary() << "\n";
  return report.pooled.n > 0 ? 0 : 1;
}

}  // namespace

void register_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  auto* s = app.add_subcommand("eval", "Score estimates against time-matched truth");
  s->add_option("--estimate", a->estimate, "Fixes CSV (or any CSV with t,x,y,z[,tag])")->required();
  s->add_option("--truth", a->truth, "Truth CSV t,x,y,z[,tag] (Vicon / UTIL gt files work as they are)")
      ->required();
  s->add_option("--tag", a->tag, "Score only this tag");
  s->add_option("--offset", a->offset, "Seconds added to estimate times before matching");
  s->add_option("--max-gap", a->max_gap, "Truth samples further apart than this are a gap, s");
  s->add_option("--lever", a->lever,
                "Truth is a body pose (qx,qy,qz,qw columns): score the point at this body-frame offset, "
                "x,y,z in m (UTIL: the tag antenna, -0.01245,0.00127,0.0908)")
      ->delimiter(',')
      ->expected(3);
  s->add_option("--dims", a->dims, "2 or 3 (default: 2 when estimates have no z)")
      ->check(CLI::IsMember({0, 2, 3}));
  s->add_flag("--align", a->align, "Also report figures after a best rigid fit (beside the raw ones)");
  s->add_flag("--json", a->json, "Print one JSON object");
  s->add_flag("--strict", a->strict, "Stop at the first bad record");
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
