// rtls loadgen: a bounded load generator for rtls serve (loopback only). Written in its own branch.
#include "commands.hpp"

namespace rtls::cli {
void register_loadgen(CLI::App& app) {
  auto* cmd = app.add_subcommand("loadgen", "send synthetic measurements to a local rtls serve (not yet built)");
  cmd->callback([] { exit_code() = 2; });
}
}  // namespace rtls::cli
