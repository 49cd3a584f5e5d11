// --diagnostics, --nlos-model and --mitigation of rtls solve and rtls track: the channel stage
// (engine/channel_stage.hpp) that classifies every range / TDOA link from its receive diagnostics
// and mitigates the epoch before it is solved.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "rtls/core/anchor.hpp"
#include "rtls/engine/channel_stage.hpp"
#include "rtls/io/diagnostics.hpp"

namespace rtls::cli {

struct NlosArgs {
  std::string diagnostics, model, mitigation = "weight", bias_model;
  double sigma_factor = 10.0;
  int min_measurements = 4;
};

void add_nlos_options(CLI::App& command, NlosArgs& a);

/// nullptr without --nlos-model; throws std::runtime_error naming the problem (a model without
/// diagnostics, an unknown mitigation, a model file that does not load).
std::unique_ptr<engine::ChannelStage> make_channel_stage(const NlosArgs& a, const AnchorSet& anchors,
                                                         io::Diagnostics& diag);

}  // namespace rtls::cli
