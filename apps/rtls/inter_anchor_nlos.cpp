#include "inter_anchor_nlos.hpp"

#include <fmt/format.h>

#include <iostream>
#include <map>
#include <tuple>

#include "rtls/io/rx_diagnostics_io.hpp"
#include "rtls/nlos/features.hpp"
#include "rtls/nlos/mitigation.hpp"
#include "rtls/nlos/model_file.hpp"

namespace rtls::cli {

void add_inter_anchor_nlos_options(CLI::App& c, InterAnchorNlosArgs& a) {
  auto* model =
      c.add_option("--nlos-model", a.model, "--inter-anchor: channel model that judges every range");
  auto* diag =
      c.add_option("--diagnostics", a.diagnostics,
                   "--inter-anchor: receive diagnostics of the ranges (inter_anchor_diagnostics.csv)");
  model->needs(diag);
  diag->needs(model);
  c.add_option("--nlos-sigma-factor", a.sigma_factor, "sigma of a range judged NLOS, x its sigma (10)")
      ->check(CLI::Range(1.0, 1000.0));
}

void mitigate_inter_anchor(const InterAnchorNlosArgs& a, std::vector<InterAnchorRange>& ranges,
                           double default_sigma, io::Diagnostics& diag) {
  if (a.model.empty()) return;
  const auto model = nlos::load_model(a.model);
  std::map<std::tuple<std::string, std::string, double>, RxDiagnostics> records;
  for (const RxDiagnostics& d : io::read_rx_diagnostics(a.diagnostics, diag)) {
    records[{d.tag, d.anchor, d.t}] = d;
    records.try_emplace({d.anchor, d.tag, d.t}, d);  // either direction finds it
  }
  int judged = 0, widened = 0, missing = 0, unreadable = 0;
  std::string first;
  for (InterAnchorRange& r : ranges) {
    const auto it = records.find({r.a, r.b, r.t});
    if (it == records.end()) {
      ++missing;
      continue;
    }
    std::optional<nlos::FeatureProblem> problem;
    const nlos::Judgement j = nlos::judge(*model, nlos::reading_of(it->second, r.range), &problem);
    if (problem) {
      if (unreadable++ == 0)
        first =
            fmt::format("{}-{} t={}: {}", io::excerpt(r.a), io::excerpt(r.b), r.t, nlos::describe(*problem));
      continue;
    }
    ++judged;
    if (j.cls == nlos::ChannelClass::kLos) continue;
    r.sigma = (r.sigma > 0.0 ? r.sigma : default_sigma) * a.sigma_factor;
    ++widened;
  }
  std::cerr << fmt::format(
      "NLOS: {} of {} inter-anchor ranges judged, {} judged not LOS had their sigma x {}", judged,
      ranges.size(), widened, a.sigma_factor);
  if (missing > 0) std::cerr << fmt::format("; {} without a diagnostics record", missing);
  if (unreadable > 0) std::cerr << fmt::format("; {} unreadable (first: {})", unreadable, first);
  std::cerr << "\n";
}

}  // namespace rtls::cli
