// `rtls report` — placeholder until its issue lands; it registers nothing.
#include "commands.hpp"

namespace rtls::cli {
void register_report(CLI::App&) {}
}  // namespace rtls::cli
