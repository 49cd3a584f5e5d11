// rtls calibrate: anchor positions without a total station.
//   --inter-anchor FILE          N-anchor self-calibration from inter-anchor ranges
//   (calib/anchor_calibration)
//   --procedure fire-rescue      the paper's guided 4-anchor procedure (calib/fire_rescue_procedure)
//   --anchors F --input F [--input F ...] --refine   tag-assisted bundle adjustment (calib/tag_assisted)
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "cli_common.hpp"
#include "commands.hpp"
#include "inter_anchor_nlos.hpp"
#include "rtls/calib/anchor_calibration.hpp"
#include "rtls/calib/fire_rescue_procedure.hpp"
#include "rtls/calib/tag_assisted.hpp"
#include "rtls/engine/epoch_grouping.hpp"
#include "rtls/io/anchors_io.hpp"
#include "rtls/io/csv.hpp"
#include "rtls/io/importers.hpp"
#include "rtls/io/inter_anchor_io.hpp"

namespace rtls::cli {
namespace {

struct CalibrateArgs {
  std::string inter_anchor, procedure, anchors, format, out;
  std::vector<std::string> inputs;
  std::vector<std::string> fix;
  std::string origin, x_axis, plane, distances;
  double fix_sigma = 0, sigma = 0.05, h = kNaN, h0 = kNaN, prior_sigma = 0.3, window = 0.1, min_height = -1e9;
  double threshold = 3.5, systematic = 0, offset_sigma = 0, smooth = 0;
  int stride = 1;
  bool json = false, delays = false, one_sided = false, refine = false, offsets = false, strict = false;
  bool no_search = false;
  InterAnchorNlosArgs nlos;
};

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// --fix ID=x,y,z with empty fields for unknown coordinates (ID=,,2.95 is a known height).
calib::AnchorPrior parse_fix(const std::string& text, double sigma) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::runtime_error("--fix '" + text +
                             "': expected ID=x,y,z (empty fields = unknown, e.g. 3=,,2.95)");
  calib::AnchorPrior p;
  p.id = text.substr(0, eq);
  p.sigma = sigma;
  std::vector<std::string_view> f;
  io::split_fields(std::string_view(text).substr(eq + 1), f);
  if (f.size() != 3) throw std::runtime_error("--fix '" + text + "': need three fields x,y,z");
  double* dst[3] = {&p.x, &p.y, &p.z};
  for (int k = 0; k < 3; ++k) {
    if (f[static_cast<size_t>(k)].empty()) continue;
    const auto v = io::parse_number(f[static_cast<size_t>(k)]);
    if (!v || !std::isfinite(*v)) throw std::runtime_error("--fix '" + text + "': bad number");
    *dst[k] = *v;
  }
  return p;
}

void write_out(const std::string& path, const AnchorSet& anchors) {
  if (path.empty()) return;
  Output out(path);
  io::write_anchors(out.stream(), anchors);
  if (path != "-") std::cerr << "wrote " << anchors.size() << " anchors to " << path << "\n";
}

int run_inter_anchor(const CalibrateArgs& a) {
  io::Diagnostics diag = make_diagnostics(a.strict);
  auto ranges = io::read_inter_anchor(a.inter_anchor, diag);
  mitigate_inter_anchor(a.nlos, ranges, a.sigma, diag);
  calib::CalibrationOptions o;
  o.origin = a.origin;
  o.x_axis = a.x_axis;
  o.plane = a.plane;
  o.default_sigma = a.sigma;
  o.estimate_delays = a.delays;
  o.one_sided = a.one_sided;
  o.outlier_threshold = a.threshold;
  o.search = !a.no_search;
  for (const auto& f : a.fix) o.priors.push_back(parse_fix(f, a.fix_sigma));
  const calib::CalibrationResult r = calib::calibrate_anchors(ranges, o);
  if (!r.ok) {
    std::cerr << "rtls calibrate: " << a.inter_anchor << ": " << r.message << "\n";
    return 1;
  }
  nlohmann::json flagged = nlohmann::json::array();
  for (const auto& rc : r.ranges)
    if (rc.flagged) {
      const auto& in = ranges[static_cast<size_t>(rc.source)];
      flagged.push_back({{"idA", in.a},
                         {"idB", in.b},
                         {"range", in.range},
                         {"residual", rc.residual},
                         {"w", number(rc.standardised)}});
    }
  nlohmann::json alternatives = nlohmann::json::array();
  for (const auto& alt : r.alternatives) {
    nlohmann::json layout = nlohmann::json::array();
    for (const auto& c : alt.anchors)
      layout.push_back({{"id", c.id}, {"x", c.position.x()}, {"y", c.position.y()}, {"z", c.position.z()}});
    alternatives.push_back({{"moved", alt.moved},
                            {"max_shift", alt.max_shift},
                            {"score_difference", alt.score_difference},
                            {"flagged_ranges", alt.flagged.size()},
                            {"anchors", layout}});
  }
  if (a.json) {
    nlohmann::json anchors = nlohmann::json::array();
    for (const auto& c : r.anchors) {
      const Vec3 s = c.sigma();
      nlohmann::json j{{"id", c.id},  {"x", c.position.x()}, {"y", c.position.y()}, {"z", c.position.z()},
                       {"sx", s.x()}, {"sy", s.y()},         {"sz", s.z()}};
      if (a.delays) {
        j["delay_m"] = c.delay;
        j["sdelay_m"] = c.delay_sigma;
      }
      anchors.push_back(j);
    }
    fmt::print("{}\n", nlohmann::json{{"anchors", anchors},
                                      {"rms_residual", number(r.rms_residual)},
                                      {"chi2", number(r.chi2)},
                                      {"dof", r.dof},
                                      {"ranges", ranges.size()},
                                      {"flagged", flagged},
                                      {"ambiguous", r.ambiguous},
                                      {"alternatives", alternatives},
                                      {"starts", r.starts},
                                      {"gauge", r.gauge}}
                           .dump());
  } else {
    fmt::print("gauge: {}\n", r.gauge);
    fmt::print("{:>8} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7}{}\n", "id", "x", "y", "z", "sx", "sy", "sz",
               a.delays ? "  delay_m  sdelay_m" : "");
    for (const auto& c : r.anchors) {
      const Vec3 s = c.sigma();
      fmt::print("{:>8} {:9.4f} {:9.4f} {:9.4f} {:7.4f} {:7.4f} {:7.4f}", c.id, c.position.x(),
                 c.position.y(), c.position.z(), s.x(), s.y(), s.z());
      if (a.delays) fmt::print("  {:7.4f}  {:8.4f}", c.delay, c.delay_sigma);
      fmt::print("\n");
    }
    fmt::print("rms_residual {:.4f} m over {} ranges, chi2 {:.2f} with {} dof\n", r.rms_residual,
               ranges.size() - static_cast<size_t>(r.flagged), r.chi2, r.dof);
    for (const auto& f : flagged)
      fmt::print("flagged: {}-{} range {:.4f} m reads {:+.4f} m off the others (w = {:.1f}); left out\n",
                 f["idA"].get<std::string>(), f["idB"].get<std::string>(), f["range"].get<double>(),
                 f["residual"].get<double>(), f["w"].is_null() ? kNaN : f["w"].get<double>());
    for (const auto& alt : r.alternatives) {
      fmt::print(
          "AMBIGUOUS: another layout fits as well (score {:+.2f}): anchor(s) {} move by up to {:.3f} m; "
          "their sigma above includes the move. Measure more pairs to that anchor to decide.\n",
          alt.score_difference, fmt::join(alt.moved, ", "), alt.max_shift);
      for (const auto& c : alt.anchors)
        if (std::find(alt.moved.begin(), alt.moved.end(), c.id) != alt.moved.end())
          fmt::print("  or {:>8} {:9.4f} {:9.4f} {:9.4f}\n", c.id, c.position.x(), c.position.y(),
                     c.position.z());
    }
  }
  write_out(a.out, r.anchor_set());
  return 0;
}

// Reads one number from the operator; empty input = skip when optional. Re-asks after a bad entry.
std::optional<double> ask(const std::string& prompt, const std::string& name, bool optional) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    fmt::print("{}{}: ", prompt, optional ? " (empty to skip)" : "");
    std::fflush(stdout);
    std::string line;
    if (!std::getline(std::cin, line)) throw std::runtime_error("input ended before " + name + " was given");
    std::vector<std::string_view> f;
    io::split_fields(line, f);
    if (f.size() == 1 && f[0].empty() && optional) {
      fmt::print("\n");
      return std::nullopt;
    }
    const auto v = f.size() == 1 ? io::parse_number(f[0]) : std::nullopt;
    if (!v) {
      fmt::print("\n  '{}' is not a number\n", line);
      continue;
    }
    if (auto err = calib::check_distance(name, *v)) {
      fmt::print("\n  {}\n", *err);
      continue;
    }
    fmt::print("{}\n", *v);
    return v;
  }
  throw std::runtime_error("no valid value for " + name + " after 3 attempts");
}

int run_fire_rescue(const CalibrateArgs& a) {
  fmt::print(
      "Fire-rescue auto-positioning (Yang, Li, Pedrycz 2023), four anchors.\n"
      "Step 1. Switch on the anchors and their Bluetooth link to the base platform.\n"
      "Step 2. Anchor 1 is the initiator (air anchor, on the ladder or drone). Its ground projection is the\n"
      "        origin. Set anchors 2 and 4 on their brackets at the same height h0 so that 2-origin-4 is a\n"
      "        right angle: anchor 2 on the +Y axis, anchor 4 on the +X axis; anchor 3 at the fourth corner\n"
      "        (numbering clockwise seen from above).\n");
  calib::FireRescueInputs in;
  std::map<std::string, double> file;
  if (!a.distances.empty()) {
    io::Diagnostics diag = make_diagnostics(a.strict);
    std::map<std::string, std::pair<double, int>> sums;
    for (const auto& r : io::read_inter_anchor(a.distances, diag)) {
      const std::string key = r.a < r.b ? r.a + "-" + r.b : r.b + "-" + r.a;
      sums[key].first += r.range;
      sums[key].second += 1;
    }
    for (const auto& [k, v] : sums) file[k] = v.first / v.second;
    if (diag.errors() > 0) {
      std::cerr << "rtls calibrate: " << a.distances << ": " << diag.summary() << "\n";
      return 2;
    }
  }
  const auto get = [&](const std::string& key, const std::string& prompt, const std::string& name,
                       bool optional) -> std::optional<double> {
    if (!a.distances.empty()) {
      const auto it = file.find(key);
      if (it == file.end()) {
        if (optional) return std::nullopt;
        throw std::runtime_error(a.distances + ": no distance between anchors " + key);
      }
      fmt::print("{}: {} m (from {})\n", prompt, it->second, a.distances);
      return it->second;
    }
    return ask(prompt, name, optional);
  };
  in.h = std::isfinite(a.h) ? a.h : *ask("Height h of anchor 1 above the ground [m]", "h", false);
  in.h0 = std::isfinite(a.h0) ? a.h0 : *ask("Bracket height h0 of anchors 2 and 4 [m]", "h0", false);
  fmt::print("Step 3. Anchor 1 is at (0, 0, {}); the origin is on the ground below it.\n", in.h);
  fmt::print("Step 4. Measure the UWB distance between anchors 1 and 2.\n");
  in.d12 = *get("1-2", "  d12 [m]", "d12", false);
  fmt::print("Step 5. Measure the UWB distance between anchors 1 and 4.\n");
  in.d14 = *get("1-4", "  d14 [m]", "d14", false);
  fmt::print(
      "Check.  Measure the diagonal between anchors 2 and 4 to verify the right angle (recommended).\n");
  in.d24 = get("2-4", "  d24 [m]", "d24", true);
  const calib::FireRescueResult r = calib::fire_rescue_procedure(in);
  for (const auto& w : r.warnings) fmt::print("warning: {}\n", w);
  if (!r.ok) {
    for (const auto& e : r.errors) std::cerr << "rtls calibrate: " << e << "\n";
    fmt::print("No anchors written: fix the placement or the distances and run the procedure again.\n");
    return 1;
  }
  fmt::print("Step 6. Anchor 3 is generated from anchors 2 and 4; the O-XYZ frame is formed:\n");
  for (const Anchor& an : r.anchors.all())
    fmt::print("  anchor {}: ({:.3f}, {:.3f}, {:.3f})\n", an.id, an.position.x(), an.position.y(),
               an.position.z());
  if (r.angle_deg) fmt::print("  angle 2-origin-4 from d24: {:.2f} deg\n", *r.angle_deg);
  write_out(a.out.empty() ? "anchors.csv" : a.out, r.anchors);
  return 0;
}

int run_refine(const CalibrateArgs& a) {
  io::Diagnostics diag = make_diagnostics(a.strict);
  const AnchorSet anchors = io::read_anchors(a.anchors, diag);
  std::optional<io::Format> format;
  if (!a.format.empty()) {
    format = io::format_from_name(a.format);
    if (!format) throw std::runtime_error("unknown format '" + a.format + "'");
  }
  std::vector<std::vector<Epoch>> flights;
  for (const std::string& input : a.inputs) {
    const auto records = io::read_measurements(input, anchors, diag, format);
    flights.push_back(engine::group_epochs(records, diag, {a.window, engine::EpochTime::kMean}));
  }
  calib::TagAssistedOptions o;
  o.prior_sigma = a.prior_sigma;
  o.min_height = a.min_height;
  o.estimate_offsets = a.offsets || a.offset_sigma > 0;
  o.offset_sigma = a.offset_sigma;
  o.systematic_error = a.systematic;
  o.epoch_stride = a.stride;
  o.smooth_sigma = a.smooth;
  o.noise.tdoa_noise = TdoaNoise::kIndependent;
  o.noise.tdoa_sigma = a.sigma > 0 ? a.sigma : o.noise.tdoa_sigma;
  o.noise.range_sigma = a.sigma > 0 ? a.sigma : o.noise.range_sigma;
  const calib::TagAssistedResult r = calib::refine_with_tag(anchors, flights, o);
  if (!r.ok) {
    std::cerr << "rtls calibrate: " << r.message << "\n";
    return 1;
  }
  if (a.json) {
    nlohmann::json out = nlohmann::json::array();
    for (int i = 0; i < r.anchors.size(); ++i) {
      const Vec3 s = r.anchor_cov[static_cast<size_t>(i)].diagonal().cwiseMax(0.0).cwiseSqrt();
      const Vec3 p = r.anchors.position(i), d = p - anchors.position(i);
      out.push_back({{"id", r.anchors[i].id},
                     {"x", p.x()},
                     {"y", p.y()},
                     {"z", p.z()},
                     {"sx", number(s.x())},
                     {"sy", number(s.y())},
                     {"sz", number(s.z())},
                     {"moved", d.norm()},
                     {"offset", r.offsets[static_cast<size_t>(i)]}});
    }
    fmt::print("{}\n", nlohmann::json{{"anchors", out},
                                      {"rms_residual", r.rms_after},
                                      {"rms_residual_before", r.rms_before},
                                      {"epochs", r.epochs_used},
                                      {"flights", flights.size()},
                                      {"modes", r.mode_ratio.size()},
                                      {"modes_moved", r.modes_kept},
                                      {"mode_ratio", r.mode_ratio},
                                      {"mode_sensitivity", r.mode_sensitivity},
                                      {"measurements", r.measurements_used}}
                           .dump());
  } else {
    fmt::print("{} flight(s), {} epochs, {} measurements; residual RMS {:.4f} -> {:.4f} m\n", flights.size(),
               r.epochs_used, r.measurements_used, r.rms_before, r.rms_after);
    fmt::print("anchor modes moved: {} of {} (systematic error {:g} m)\n", r.modes_kept, r.mode_ratio.size(),
               a.systematic);
    fmt::print("{:>8} {:>9} {:>9} {:>9} {:>7} {:>7} {:>7} {:>7}\n", "id", "x", "y", "z", "sx", "sy", "sz",
               "moved");
    for (int i = 0; i < r.anchors.size(); ++i) {
      const Vec3 s = r.anchor_cov[static_cast<size_t>(i)].diagonal().cwiseMax(0.0).cwiseSqrt();
      const Vec3 p = r.anchors.position(i);
      fmt::print("{:>8} {:9.4f} {:9.4f} {:9.4f} {:7.4f} {:7.4f} {:7.4f} {:7.4f}\n", r.anchors[i].id, p.x(),
                 p.y(), p.z(), s.x(), s.y(), s.z(), (p - anchors.position(i)).norm());
    }
  }
  write_out(a.out, r.anchors);
  return 0;
}

}  // namespace

void register_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  auto* s = app.add_subcommand("calibrate",
                               "Anchor positions from inter-anchor ranges, the fire-rescue "
                               "procedure, or a tag moved through the site");
  s->add_option("--inter-anchor", a->inter_anchor, "Inter-anchor ranges CSV idA,idB,range[,sigma][,t]");
  s->add_option("--procedure", a->procedure, "Guided procedure: fire-rescue")
      ->check(CLI::IsMember({"fire-rescue"}));
  s->add_option("--fix", a->fix, "Known coordinates ID=x,y,z (empty field = unknown; ID=,,z = known height)");
  s->add_option("--fix-sigma", a->fix_sigma, "1 sigma of the --fix coordinates (0 = exact)");
  s->add_option("--origin", a->origin, "Gauge: anchor at the origin (default: first anchor in the file)");
  s->add_option("--x-axis", a->x_axis, "Gauge: anchor on +X");
  s->add_option("--plane", a->plane, "Gauge: anchor in the XY half-plane y > 0");
  s->add_option("--sigma", a->sigma, "1 sigma of ranges without one (m)");
  add_inter_anchor_nlos_options(*s, a->nlos);
  s->add_flag("--delays", a->delays, "Estimate per-anchor antenna delays (range offsets)");
  s->add_flag("--one-sided", a->one_sided, "Flag only ranges that read long (NLOS)");
  s->add_option("--threshold", a->threshold, "Standardised-residual threshold for flagging a range");
  s->add_flag("--no-search", a->no_search,
              "One robust fit from the MDS start instead of the consensus search over starts (faster; can "
              "settle on a wrong layout when pairs are blocked, and reports no ambiguity)");
  s->add_option("--h", a->h, "fire-rescue: height of anchor 1 (asked if absent)");
  s->add_option("--h0", a->h0, "fire-rescue: bracket height of anchors 2 and 4 (asked if absent)");
  s->add_option("--distances", a->distances,
                "fire-rescue: distances CSV idA,idB,range (else typed on stdin)");
  s->add_option("--anchors", a->anchors, "refine: initial anchors CSV");
  s->add_option("--input", a->inputs,
                "refine: measurements of a tag moved through the site (repeat per flight)");
  s->add_option("--format", a->format, "refine: measurement format (detected if absent)");
  s->add_flag("--refine", a->refine, "Tag-assisted refinement of --anchors from --input");
  s->add_option("--prior-sigma", a->prior_sigma, "refine: 1 sigma of the initial anchor positions (m)");
  s->add_option("--window", a->window, "refine: epoch grouping window (s)");
  s->add_option("--min-height", a->min_height, "refine: skip epochs whose start fix is below this (m)");
  s->add_flag("--offsets", a->offsets, "refine: estimate per-anchor offsets");
  s->add_option("--offset-sigma", a->offset_sigma,
                "refine: prior 1 sigma of the offsets (m; implies --offsets)");
  s->add_option("--systematic", a->systematic,
                "refine: measurement error that does not average out (m); anchor modes it would move by "
                "more than the prior are held");
  s->add_option("--stride", a->stride, "refine: use every k-th epoch of each flight")
      ->check(CLI::PositiveNumber);
  s->add_option("--smooth", a->smooth, "refine: tag motion prior, 1 sigma of the speed (m/s; 0 = none)");
  s->add_option("--out", a->out, "Write the anchors CSV here (fire-rescue default: anchors.csv)");
  s->add_flag("--json", a->json, "Print JSON");
  s->add_flag("--strict", a->strict, "Stop at the first bad input line");
  s->callback([a] {
    const int modes = !a->inter_anchor.empty() + !a->procedure.empty() + a->refine;
    if (modes != 1) throw std::runtime_error("give exactly one of --inter-anchor, --procedure or --refine");
    if (!a->nlos.model.empty() && a->inter_anchor.empty())
      throw std::runtime_error("--nlos-model judges inter-anchor ranges: it needs --inter-anchor");
    if (!a->inter_anchor.empty())
      exit_code() = run_inter_anchor(*a);
    else if (!a->procedure.empty())
      exit_code() = run_fire_rescue(*a);
    else {
      if (a->anchors.empty() || a->inputs.empty())
        throw std::runtime_error("--refine needs --anchors and --input");
      exit_code() = run_refine(*a);
    }
  });
}

}  // namespace rtls::cli
