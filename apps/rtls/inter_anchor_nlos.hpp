// rtls calibrate --inter-anchor … --nlos-model M --diagnostics D: every inter-anchor range is
// classified from its receive-diagnostics record (tag = one anchor, anchor = the other, the same t:
// the simulator's inter_anchor_diagnostics.csv), and a range judged not LOS has its σ widened, so
// that a blocked pair cannot pull the anchor map. Without --nlos-model nothing changes.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "rtls/core/inter_anchor.hpp"
#include "rtls/io/diagnostics.hpp"

namespace rtls::cli {

struct InterAnchorNlosArgs {
  std::string model, diagnostics;
  double sigma_factor = 10.0;
};

void add_inter_anchor_nlos_options(CLI::App& command, InterAnchorNlosArgs& a);

/// σ × sigma_factor (σ = default_sigma where a range has none) for each range judged NLOS or MP;
/// prints one summary line (judged, widened, without a record, unreadable with the first reason).
void mitigate_inter_anchor(const InterAnchorNlosArgs& a, std::vector<InterAnchorRange>& ranges,
                           double default_sigma, io::Diagnostics& diag);

}  // namespace rtls::cli
