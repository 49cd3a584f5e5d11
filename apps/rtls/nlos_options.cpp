#include "nlos_options.hpp"

#include <fmt/format.h>

#include <iostream>

#include "rtls/io/rx_diagnostics_io.hpp"
#include "rtls/nlos/model_file.hpp"

namespace rtls::cli {

void add_nlos_options(CLI::App& c, NlosArgs& a) {
  auto* model = c.add_option("--nlos-model", a.model, "Channel model (rtls nlos train) for NLOS mitigation");
  auto* diag =
      c.add_option("--diagnostics", a.diagnostics,
                   "Receive diagnostics CSV (docs/formats.md), e.g. the simulator's diagnostics.csv");
  model->needs(diag);
  diag->needs(model);
  c.add_option("--mitigation", a.mitigation,
               "weight (Algorithm 2, default), scale, exclude, correct or none");
  c.add_option("--bias-model", a.bias_model, "correct: range-error model (rtls nlos train --target error)")
      ->needs(model);
  c.add_option("--nlos-sigma-factor", a.sigma_factor,
               "scale: sigma of a surely-NLOS measurement, x sigma (10)")
      ->check(CLI::Range(1.0, 1000.0));
  c.add_option("--min-measurements", a.min_measurements, "exclude: never keep fewer than this many (4)")
      ->check(CLI::Range(1, 48));
}

std::unique_ptr<engine::ChannelStage> make_channel_stage(const NlosArgs& a, const AnchorSet& anchors,
                                                         io::Diagnostics& diag) {
  if (a.model.empty()) return nullptr;
  const auto mode = nlos::mitigation_by_name(a.mitigation);
  if (!mode)
    throw std::runtime_error("--mitigation must be weight, scale, exclude, correct or none, not '" +
                             a.mitigation + "'");
  if (*mode == nlos::Mitigation::kCorrect && a.bias_model.empty())
    throw std::runtime_error("--mitigation correct needs --bias-model (rtls nlos train --target error)");
  nlos::MitigationOptions o;
  o.mode = *mode;
  o.sigma_factor = a.sigma_factor;
  o.min_measurements = a.min_measurements;
  auto stage = std::make_unique<engine::ChannelStage>(
      nlos::load_model(a.model), o, anchors,
      a.bias_model.empty() ? nullptr : nlos::load_range_error_model(a.bias_model));
  size_t unknown = 0;
  std::string first;
  for (const RxDiagnostics& d : io::read_rx_diagnostics(a.diagnostics, diag))
    if (!stage->add(d) && unknown++ == 0) first = d.anchor;
  if (unknown > 0)
    std::cerr << fmt::format("{}: {} records of anchors not in the anchor file skipped (first: '{}')\n",
                             a.diagnostics, unknown, io::excerpt(first));
  const auto& info = stage->model().info();
  std::cerr << fmt::format("NLOS: {} {}-class model on {} diagnostics records, mitigation {}\n",
                           nlos::model_kind_name(info.kind), info.classes, stage->records(), a.mitigation);
  return stage;
}

}  // namespace rtls::cli
