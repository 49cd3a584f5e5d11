// rtls serve: the real-time server (docs/server.md).
#include "commands.hpp"

namespace rtls::cli {
void register_serve(CLI::App& app) {
  auto* cmd = app.add_subcommand("serve", "run the real-time server (not yet built)");
  cmd->callback([] { exit_code() = 2; });
}
}  // namespace rtls::cli
