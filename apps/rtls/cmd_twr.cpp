// rtls twr: (1) the TWR clock-drift / TEEM error of one configuration, in closed form and by
// simulating N message exchanges with drifting clocks; (2) with --log, raw TWR timestamp logs → a
// `ranges` file.
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "rtls/core/constants.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/measurements_io.hpp"
#include "rtls/io/twr_log_io.hpp"
#include "rtls/ranging/twr_error.hpp"
#include "rtls/ranging/twr_exchange.hpp"

namespace rtls::cli {
namespace {

constexpr double kPpm = 1e-6;

struct TwrArgs {
  std::string method = "altds";
  double distance = kNaN, reply_a = kNaN, reply_b = kNaN, drift_a = kNaN, drift_b = kNaN;
  double xi = 0.0, t_ack = 0.0, timestamp_noise = 0.0, reply_jitter = 0.0;
  int trials = 1000;
  uint64_t seed = 1;
  bool json = false, air = false, strict = false;
  std::string log, anchors, out;
  double tag_delay = 0.0, sigma = 0.0;
};

ranging::TwrMethod parse_method(const std::string& name) {
  const auto m = ranging::parse_twr_method(name);
  if (!m) throw std::runtime_error("--method must be ss, sds, altds or ads, not '" + name + "'");
  return *m;
}

int run_model(const TwrArgs& a) {
  const std::pair<const char*, double> required[] = {{"--distance", a.distance},
                                                     {"--reply-a", a.reply_a},
                                                     {"--reply-b", a.reply_b},
                                                     {"--drift-a", a.drift_a},
                                                     {"--drift-b", a.drift_b}};
  for (const auto& [name, value] : required)
    if (!std::isfinite(value)) throw std::runtime_error(std::string(name) + " is required (or use --log)");
  if (a.distance < 0 || a.reply_a < 0 || a.reply_b < 0)
    throw std::runtime_error("distance and replies must be ≥ 0");
  if (a.trials < 1) throw std::runtime_error("--trials must be ≥ 1");
  const ranging::TwrMethod method = parse_method(a.method);
  const double c = a.air ? kSpeedOfLightAir : kSpeedOfLightVacuum;
  const double tof = a.distance / c;
  const ranging::TwrErrorModel model{a.drift_a * kPpm, a.drift_b * kPpm, a.xi * kPpm, a.xi * kPpm, a.t_ack};
  const double analytic = ranging::tof_error_closed_form(method, tof, a.reply_a, a.reply_b, model);

  ranging::ExchangeConfig cfg;
  cfg.method = method;
  cfg.distance = a.distance;
  cfg.speed_of_light = c;
  cfg.reply_a = a.reply_a;
  cfg.reply_b = a.reply_b;
  cfg.reply_jitter = a.reply_jitter;
  cfg.xi_aba = cfg.xi_bab = a.xi * kPpm;
  cfg.t_ack = a.t_ack;
  cfg.timestamp_noise = a.timestamp_noise;
  const ranging::TwrMonteCarlo mc =
      ranging::run_twr_monte_carlo(cfg, a.drift_a * kPpm, a.drift_b * kPpm, a.trials, a.seed);

  if (a.json) {
    const nlohmann::json j{{"method", ranging::twr_method_name(method)},
                           {"distance_m", a.distance},
                           {"speed_of_light", c},
                           {"analytic_error_s", analytic},
                           {"analytic_error_m", analytic * c},
                           {"sim_mean_error_s", mc.mean_tof_error},
                           {"sim_std_error_s", mc.std_tof_error},
                           {"sim_mean_error_m", mc.mean_range_error},
                           {"sim_std_error_m", mc.std_range_error},
                           {"sim_rmse_m", mc.rmse_range},
                           {"trials", mc.trials},
                           {"seed", a.seed}};
    fmt::print("{}\n", j.dump());
    return 0;
  }
  fmt::print("{} at {} m: replies A {} s, B {} s; drifts A {:+} ppm, B {:+} ppm; xi {} ppm; c = {} m/s\n",
             ranging::twr_method_name(method), a.distance, a.reply_a, a.reply_b, a.drift_a, a.drift_b, a.xi,
             c);
  fmt::print("analytic ToF error   {:+.4f} ns  ({:+.4f} m)\n", analytic * 1e9, analytic * c);
  fmt::print("simulated, {} exchanges (seed {}): mean {:+.4f} ns ({:+.4f} m), SD {:.4f} ns ({:.4f} m)\n",
             mc.trials, a.seed, mc.mean_tof_error * 1e9, mc.mean_range_error, mc.std_tof_error * 1e9,
             mc.std_range_error);
  return 0;
}

int run_log(const TwrArgs& a) {
  if (a.anchors.empty()) throw std::runtime_error("--log needs --anchors");
  io::Diagnostics diag = make_diagnostics(a.strict);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  io::TwrLogOptions o;
  o.method = parse_method(a.method);
  o.tag_delays = ranging::AntennaDelays::symmetric(a.tag_delay);
  o.range.speed_of_light = a.air ? kSpeedOfLightAir : kSpeedOfLightVacuum;
  o.sigma = a.sigma;
  const auto records = io::read_twr_log(a.log, anchors, o, diag);
  Output out(a.out);
  io::write_ranges(out.stream(), records, anchors);
  fmt::print(stderr, "{}: {} ranges; {}\n", a.log, records.size(), diag.summary());
  return diag.errors() > 0 && records.empty() ? 1 : 0;
}

}  // namespace

void register_twr(CLI::App& app) {
  auto a = std::make_shared<TwrArgs>();
  auto* s = app.add_subcommand("twr", "TWR error model vs simulated exchanges, or raw TWR logs → ranges");
  s->add_option("--method", a->method, "ss|sds|altds|ads (log mode: default for rows without a method)");
  s->add_option("--distance", a->distance, "True distance, m");
  s->add_option("--reply-a", a->reply_a, "A's (initiator's) reply delay, s");
  s->add_option("--reply-b", a->reply_b, "B's (responder's) reply delay, s");
  s->add_option("--drift-a", a->drift_a, "A's clock drift, ppm (A measures a true τ as (1 + e)·τ)");
  s->add_option("--drift-b", a->drift_b, "B's clock drift, ppm");
  s->add_option("--xi", a->xi, "TEEM relative round-trip delay error ξ (both rounds), ppm");
  s->add_option("--t-ack", a->t_ack, "ADS acknowledgement processing time, s");
  s->add_option("--timestamp-noise", a->timestamp_noise, "1σ of every simulated timestamp, s (default 0)");
  s->add_option("--reply-jitter", a->reply_jitter, "1σ of every simulated reply delay, s (default 0)");
  s->add_option("--trials", a->trials, "Simulated exchanges (default 1000)");
  s->add_option("--seed", a->seed, "Random seed (default 1)");
  s->add_flag("--json", a->json, "Print JSON");
  s->add_flag("--air", a->air, "Use c in air (299 702 547 m/s) instead of vacuum c");
  s->add_option("--log", a->log, "Raw TWR timestamp log (docs/formats.md) → ranges");
  s->add_option("--anchors", a->anchors, "Anchors CSV (log mode; `delay` = antenna delay, s)");
  s->add_option("--out", a->out, "Output ranges CSV (log mode; default stdout)");
  s->add_option("--tag-delay", a->tag_delay, "Tag (initiator) antenna delay, s (log mode)");
  s->add_option("--sigma", a->sigma, "1σ written into each range, m (log mode)");
  s->add_flag("--strict", a->strict, "Stop at the first bad record");
  s->callback([a] { exit_code() = a->log.empty() ? run_model(*a) : run_log(*a); });
}

}  // namespace rtls::cli
