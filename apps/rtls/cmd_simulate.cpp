// `rtls simulate` — placeholder until its issue lands; it registers nothing.
#include "commands.hpp"

namespace rtls::cli {
void register_simulate(CLI::App&) {}
}  // namespace rtls::cli
