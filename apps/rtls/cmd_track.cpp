// rtls track: per-tag Bayesian tracking (KF on one-shot fixes, EKF / UKF on raw measurements) of a
// measurement file, written in the fix format of `rtls solve`.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <set>

#include "cli_common.hpp"
#include "commands.hpp"
#include "nlos_options.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/engine/tracking.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/fixes_io.hpp"
#include "rtls/io/importers.hpp"

namespace rtls::cli {
namespace {

struct TrackArgs {
  std::string anchors, input, heights, format, out;
  std::string filter = "ekf", model = "cv", pre = "gn", init = "consensus";
  std::string update = "sequential", robust = "huber", tdoa_noise;
  double window = -1.0;
  int dims = 3;
  double height = kNaN, height_sigma = 0.0;
  bool strict = false;
  double range_sigma = 0.0, tdoa_sigma = 0.0, aoa_sigma_deg = 0.0;
  track::TrackerOptions o;  // defaults of the library, overridden by the options below
  bool no_gate = false, no_divergence = false, fixed_noise = false;
  double min_solved = 0.0;
  int confirm_epochs = track::ConfirmOptions{}.epochs;
  NlosArgs nlos;
};

// The tracker's options from the command line (a.o holds the numeric ones CLI11 filled in directly).
void apply_filter_options(TrackArgs& a) {
  track::TrackerOptions& o = a.o;
  if (a.filter == "kf")
    o.filter = track::FilterKind::kKf;
  else if (a.filter == "ekf")
    o.filter = track::FilterKind::kEkf;
  else if (a.filter == "ukf")
    o.filter = track::FilterKind::kUkf;
  else
    throw std::runtime_error("--filter must be kf, ekf or ukf");
  if (a.model == "cv")
    o.motion = track::MotionKind::kConstantVelocity;
  else if (a.model == "ca")
    o.motion = track::MotionKind::kConstantAcceleration;
  else
    throw std::runtime_error("--model must be cv or ca");
  const auto pre = method_from_name(a.pre), init = method_from_name(a.init);
  if (!pre) throw std::runtime_error("unknown --pre method '" + a.pre + "'");
  if (!init) throw std::runtime_error("unknown --init method '" + a.init + "'");
  o.pre_method = *pre;
  o.init_method = *init;
  if (a.update == "sequential")
    o.update = track::UpdateMode::kSequential;
  else if (a.update == "batch")
    o.update = track::UpdateMode::kBatch;
  else
    throw std::runtime_error("--update must be sequential or batch");
  if (const auto loss = loss_from_name(a.robust))
    o.robust = *loss;
  else
    throw std::runtime_error("--robust must be none, huber, cauchy or tukey");
  if (o.bias.sigma < 0 || o.bias.walk < 0)
    throw std::runtime_error("--anchor-bias and --bias-walk must be >= 0");
  if (o.bias.enabled() && o.filter == track::FilterKind::kKf)
    throw std::runtime_error("--anchor-bias needs --filter ekf or ukf (the KF sees positions, not ranges)");
  if (a.no_gate) o.gate.enabled = false;
  if (a.no_divergence) o.divergence.enabled = false;
  if (a.confirm_epochs == 0) o.confirm.enabled = false;
  if (a.confirm_epochs > 0) o.confirm.epochs = a.confirm_epochs;
  if (a.fixed_noise) o.adaptive.enabled = false;
  if (a.dims == 2) {
    if (!std::isfinite(a.height)) throw std::runtime_error("--dims 2 needs --height H (the tag height, m)");
    o.solve.fixed_height = a.height;
  }
  if (a.range_sigma > 0) o.solve.noise.range_sigma = a.range_sigma;
  if (a.tdoa_sigma > 0) o.solve.noise.tdoa_sigma = a.tdoa_sigma;
  if (a.aoa_sigma_deg > 0) o.solve.noise.aoa_sigma = deg2rad(a.aoa_sigma_deg);
}

int run(TrackArgs& a) {
  apply_filter_options(a);
  track::TrackerOptions& o = a.o;
  std::optional<io::Format> format;
  if (!a.format.empty()) {
    format = io::format_from_name(a.format);
    if (!format) throw std::runtime_error("unknown format '" + a.format + "'");
  }

  io::Diagnostics diag = make_diagnostics(a.strict);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  const auto channel = make_channel_stage(a.nlos, anchors, diag);
  std::set<std::pair<std::string, double>> mitigated;  // (tag, t) of epochs with mitigated measurements
  if (o.bias.enabled() && anchors.size() > track::kMaxBiasStates)
    throw std::runtime_error(fmt::format("--anchor-bias: {} anchors, at most {} can have a bias state",
                                         anchors.size(), track::kMaxBiasStates));
  // Streaming: records → epochs → tracker as the file is read (--smooth holds the fixes to the end).
  auto in = io::open_input(a.input, diag);
  io::CsvReader reader(in, a.input, diag);
  if (!format) format = io::detect_format(reader.header());
  const bool util = format == io::Format::kUtilTdoa;
  double window = a.window;
  if (window < 0) window = util ? 0.05 : 0.0;
  o.solve.noise.tdoa_noise = tdoa_noise_option(a.tdoa_noise, util);
  engine::GroupingOptions g;
  g.window = window;
  g.time_ordered = true;

  Output out(a.out);
  io::write_fixes_header(out.stream());
  int printed = 0;
  engine::TrackingRun run(
      anchors, o,
      [&](const Fix& f) {
        if (!mitigated.contains({f.tag, f.t})) return io::write_fix(out.stream(), f);
        Fix flagged = f;
        flagged.flags |= fix_flag::kNlos;
        io::write_fix(out.stream(), flagged);
      },
      [&](const engine::TrackSkip& s) {
        if (s.event == track::TrackEvent::kWaitingForInit) return;  // counted in the summary
        if (printed++ < 20)
          std::cerr << fmt::format("epoch t={:.6f} tag={}: {}: {}\n", s.t, io::excerpt(s.tag),
                                   track::track_event_name(s.event), s.message);
      });
  const std::optional<HeightMeas> mounting = mounting_height(a.dims, a.height, a.height_sigma);
  engine::EpochGrouper grouper(
      diag, g,
      [&](Epoch&& e) {
        if (mounting) e.add(*mounting);
        if (channel) {
          const auto m = channel->apply(e);
          if (m.down_weighted + m.excluded + m.corrected > 0) mitigated.insert({e.tag, e.t});
        }
        run.process(e);
      },
      a.input);
  SideInput side(a.heights, anchors, diag);
  read_merged(reader, anchors, format, side, grouper);
  const auto stats = run.finish();
  std::cerr << fmt::format("rtls track: {} with {} {}", stats.summary(), a.filter, a.model);
  if (o.filter == track::FilterKind::kKf) std::cerr << " on " << a.pre;
  if (o.smooth_lag > 0)
    std::cerr << fmt::format(", smoothed with a {} s lag", o.smooth_lag);
  else if (o.record_steps)
    std::cerr << ", smoothed (RTS)";
  if (!diag.empty()) std::cerr << "; " << diag.summary();
  std::cerr << "\n";
  if (channel) std::cerr << channel->totals().summary() << "\n";
  for (const auto& [tag, scales] : stats.noise_scales) {
    std::cerr << "learned noise, tag " << tag << ":";
    for (const auto& k : scales)
      std::cerr << fmt::format(" {} sigma x{:.2f} ({:.0f} % of its variance persistent)", k.kind, k.scale,
                               100.0 * k.persistent);
    std::cerr << "\n";
  }
  for (const auto& [tag, biases] : stats.anchor_biases) {
    std::cerr << "anchor biases (m), tag " << tag << ":";
    for (size_t i = 0; i < biases.size(); ++i)
      std::cerr << fmt::format(" {}={:+.3f}", anchors[static_cast<int>(i)].id, biases[i]);
    std::cerr << "\n";
  }
  return solved_exit_code("track", stats.totals.epochs, stats.totals.fixes, a.min_solved);
}

}  // namespace

void register_track(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  auto* s = app.add_subcommand("track", "Per-tag tracking (KF / EKF / UKF) of a measurement file into fixes");
  s->add_option("--anchors", a->anchors, "Anchors CSV: id,x,y,z[,delay]")->required();
  s->add_option("--input", a->input, "Measurements: ranges, tdoa, aoa CSV or a dataset format")->required();
  s->add_option("--format", a->format,
                "ranges|tdoa|aoa|util-tdoa|bielefeld-twr|heights (default: from the header)");
  s->add_option("--filter", a->filter, "kf (smooths --pre fixes) | ekf | ukf (default ekf)");
  s->add_option("--model", a->model, "Motion model: cv (default) | ca");
  s->add_option("--pre", a->pre, "kf: one-shot method whose fixes are smoothed (default gn)");
  s->add_option("--init", a->init, "ekf/ukf: one-shot method that (re-)initialises (default consensus)");
  s->add_option("--out", a->out, "Fixes CSV (default stdout)");
  s->add_option("--window", a->window, "Group records of one tag within this many seconds (util-tdoa: 0.05)");
  s->add_option("--dims", a->dims, "3 (default) or 2 for the fixed-height mode")
      ->check(CLI::IsMember({2, 3}));
  add_height_options(*s, a->height, a->height_sigma, a->heights);
  s->add_flag("--strict", a->strict, "Stop at the first bad record with a non-zero exit");
  s->add_option("--range-sigma", a->range_sigma, "Default range 1 sigma, m (0.10)");
  s->add_option("--tdoa-sigma", a->tdoa_sigma, "Default TDOA 1 sigma, m (0.10)");
  s->add_option("--aoa-sigma-deg", a->aoa_sigma_deg, "Default angle 1 sigma, degrees (1.0)");
  s->add_option("--tdoa-noise", a->tdoa_noise, "correlated (infrastructure blinks) or independent");
  s->add_option("--accel-density", a->o.accel_density, "CV white-acceleration density, m^2/s^3")
      ->capture_default_str();
  s->add_option("--jerk-density", a->o.jerk_density, "CA white-jerk density, m^2/s^5")->capture_default_str();
  s->add_option("--z-factor", a->o.z_factor, "3D: z-axis density factor")->capture_default_str();
  s->add_option("--update", a->update, "ekf: sequential (scalar rows, default) | batch");
  s->add_option("--iterations", a->o.iterations, "ekf batch: iterated-EKF steps")->capture_default_str();
  s->add_option("--robust", a->robust,
                "none | huber (default) | cauchy | tukey: R inflation by the innovation");
  s->add_option("--robust-k", a->o.robust_k, "Robust threshold, sigma of the innovation")
      ->capture_default_str();
  s->add_option("--gate-sigma", a->o.gate.threshold, "Gate on |innovation| / sigma")->capture_default_str();
  s->add_option("--gate-window", a->o.gate.integrator_size, "Gate hysteresis integrator, s")
      ->capture_default_str();
  s->add_flag("--no-gate", a->no_gate, "Accept every physically possible measurement");
  s->add_flag("--fixed-noise", a->fixed_noise,
              "ekf/ukf: keep the configured sigmas (no learned noise; docs/tracking.md, adaptive noise)");
  s->add_option("--noise-window", a->o.adaptive.window, "ekf/ukf: memory of the learned noise, rows")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  s->add_option("--noise-quantile", a->o.adaptive.quantile,
                "ekf/ukf: the learned sigma matches this quantile of |residual| / sigma (in sigma)")
      ->check(CLI::Range(0.3, 3.0))
      ->capture_default_str();
  s->add_flag("--no-divergence", a->no_divergence, "Do not re-initialise on a detected divergence");
  s->add_option(
       "--confirm-epochs", a->confirm_epochs,
       "ekf/ukf: a (re)start is flagged unconfirmed, and redone if they contradict it, for this many "
       "epochs (0 = believe every start)")
      ->check(CLI::Range(0, 1000))
      ->capture_default_str();
  s->add_option("--max-gap", a->o.max_gap, "Re-initialise after a gap longer than this, s")
      ->capture_default_str();
  s->add_flag("--smooth", a->o.record_steps,
              "Offline: smooth every fix from the whole log (RTS), written at the end with flag smoothed");
  s->add_option("--lag", a->o.smooth_lag,
                "Fixed-lag smoothing: each fix is written this many seconds late, smoothed (RTS) over the "
                "fixes up to then, with flag smoothed (as the server would; 0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->excludes("--smooth");
  s->add_option("--anchor-bias", a->o.bias.sigma,
                "ekf/ukf: per-anchor bias states with this prior 1 sigma, m (0 = off)")
      ->capture_default_str();
  s->add_option("--bias-walk", a->o.bias.walk, "Random-walk density of the anchor biases, m^2/s")
      ->capture_default_str();
  s->add_option("--ukf-alpha", a->o.ukf.alpha, "UKF sigma-point spread alpha")->capture_default_str();
  s->add_option("--ukf-beta", a->o.ukf.beta, "UKF beta")->capture_default_str();
  s->add_option("--ukf-kappa", a->o.ukf.kappa, "UKF kappa")->capture_default_str();
  add_nlos_options(*s, a->nlos);
  add_min_solved_option(*s, a->min_solved);
  s->callback([a] { exit_code() = run(*a); });
}

}  // namespace rtls::cli
