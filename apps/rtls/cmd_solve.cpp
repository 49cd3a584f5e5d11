// rtls solve: one-shot fixes for every epoch of a measurement file.
#include <fmt/format.h>

#include <cmath>
#include <iostream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "nlos_options.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/core/method_names.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/engine/one_shot.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/fixes_io.hpp"
#include "rtls/io/importers.hpp"

namespace rtls::cli {
namespace {

struct SolveArgs {
  std::string anchors, input, heights, format, out;
  std::string method = "robust";  // the server's default one-shot solver: Huber IRLS from a GN start
  double window = -1.0;
  int dims = 3;
  double height = kNaN, height_sigma = 0.0;
  bool strict = false;
  double range_sigma = 0.0, tdoa_sigma = 0.0, aoa_sigma_deg = 0.0;
  std::string tdoa_noise;
  std::string loss = "huber";
  double min_solved = 0.0;
  int max_iterations = 30;
  NlosArgs nlos;
};

int run(const SolveArgs& a) {
  const auto method = method_from_name(a.method);
  if (!method)
    throw std::runtime_error("unknown method '" + a.method + "' (one of: " + method_list(true) + ")");
  if (*method == Method::kKf || *method == Method::kEkf || *method == Method::kUkf)
    throw std::runtime_error("'" + a.method + "' is a tracking filter: use rtls track --filter " + a.method);
  std::optional<io::Format> format;
  if (!a.format.empty()) {
    format = io::format_from_name(a.format);
    if (!format) throw std::runtime_error("unknown format '" + a.format + "'");
  }
  SolveOptions o;
  if (a.dims == 2) {
    if (!std::isfinite(a.height)) throw std::runtime_error("--dims 2 needs --height H (the tag height, m)");
    o.fixed_height = a.height;
  }
  if (a.range_sigma > 0) o.noise.range_sigma = a.range_sigma;
  if (a.tdoa_sigma > 0) o.noise.tdoa_sigma = a.tdoa_sigma;
  if (a.aoa_sigma_deg > 0) o.noise.aoa_sigma = deg2rad(a.aoa_sigma_deg);
  o.max_iterations = a.max_iterations;
  const auto loss = loss_from_name(a.loss);
  if (!loss || *loss == Loss::kNone) throw std::runtime_error("--loss must be huber, cauchy or tukey");
  o.loss = *loss;

  io::Diagnostics diag = make_diagnostics(a.strict);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  const auto channel = make_channel_stage(a.nlos, anchors, diag);
  // Streaming: records → epochs → fixes as the file is read, so memory does not grow with the file.
  auto in = io::open_input(a.input, diag);
  io::CsvReader reader(in, a.input, diag);

  // Tag-side TDoA (UTIL) has one difference per time stamp, each from its own packet: group them by a
  // short window and treat them as independent unless the user says otherwise.
  if (!format) format = io::detect_format(reader.header());
  const bool util = format == io::Format::kUtilTdoa;
  double window = a.window;
  if (window < 0) {
    window = util ? 0.05 : 0.0;
    if (util) std::cerr << "note: util-tdoa has one difference per time stamp; grouping with --window 0.05\n";
  }
  o.noise.tdoa_noise = tdoa_noise_option(a.tdoa_noise, util);

  engine::GroupingOptions g;
  g.window = window;
  g.time_ordered = true;

  Output out(a.out);
  io::write_fixes_header(out.stream());
  int printed = 0;
  engine::OneShotStats stats;
  // A fix comes right after its epoch went through the channel stage, which says what it did.
  const auto on_fix = [&](const Fix& f) {
    if (!channel) return io::write_fix(out.stream(), f);
    Fix described = f;
    channel->describe(described);
    io::write_fix(out.stream(), described);
  };
  const auto on_failure = [&](const engine::SolveFailure& f) {
    if (printed++ < 20)
      std::cerr << fmt::format("epoch t={:.6f} tag={}: {}: {}\n", f.t, io::excerpt(f.tag),
                               status_name(f.status), f.message);
  };
  const std::optional<HeightMeas> mounting = mounting_height(a.dims, a.height, a.height_sigma);
  engine::EpochGrouper grouper(
      diag, g,
      [&](Epoch&& e) {
        if (mounting) e.add(*mounting);
        if (channel) channel->apply(e);
        engine::solve_epoch(e, anchors, *method, o, stats, on_fix, on_failure);
      },
      a.input);
  SideInput side(a.heights, anchors, diag);
  read_merged(reader, anchors, format, side, grouper);
  std::cerr << fmt::format("rtls solve: {} with {}", stats.summary(), a.method);
  if (!diag.empty()) std::cerr << "; " << diag.summary();
  std::cerr << "\n";
  if (channel) std::cerr << channel->totals().summary() << "\n";
  return solved_exit_code("solve", stats.epochs, stats.fixes, a.min_solved);
}

}  // namespace

void register_solve(CLI::App& app) {
  auto a = std::make_shared<SolveArgs>();
  auto* s =
      app.add_subcommand("solve", "One-shot fixes (with covariance) for every epoch of a measurement file");
  s->add_option("--anchors", a->anchors, "Anchors CSV: id,x,y,z[,delay]")->required();
  s->add_option("--input", a->input, "Measurements: ranges, tdoa, aoa CSV or a dataset format")->required();
  s->add_option("--format", a->format,
                "ranges|tdoa|aoa|util-tdoa|bielefeld-twr|heights (default: from the header)");
  std::string names;
  for (auto n : method_names()) names += (names.empty() ? "" : "|") + std::string(n);
  s->add_option("--method", a->method, names + " (default robust; any case)");
  s->add_option("--out", a->out, "Fixes CSV (default stdout)");
  s->add_option("--window", a->window,
                "Group records of one tag within this many seconds (default: equal t)");
  s->add_option("--dims", a->dims, "3 (default) or 2 for the fixed-height mode")
      ->check(CLI::IsMember({2, 3}));
  add_height_options(*s, a->height, a->height_sigma, a->heights);
  s->add_flag("--strict", a->strict, "Stop at the first bad record with a non-zero exit");
  s->add_option("--range-sigma", a->range_sigma, "Default range 1 sigma, m (0.10)");
  s->add_option("--tdoa-sigma", a->tdoa_sigma, "Default TDOA 1 sigma, m (0.10)");
  s->add_option("--aoa-sigma-deg", a->aoa_sigma_deg, "Default angle 1 sigma, degrees (1.0)");
  s->add_option("--tdoa-noise", a->tdoa_noise, "correlated (infrastructure blinks) or independent");
  s->add_option("--loss", a->loss, "Robust loss for --method robust: huber|cauchy|tukey");
  s->add_option("--max-iterations", a->max_iterations, "Iteration limit of gn/lm/robust")
      ->check(CLI::Range(1, 1000));
  add_nlos_options(*s, a->nlos);
  add_min_solved_option(*s, a->min_solved);
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
