// `rtls twr` — placeholder until its issue lands; it registers nothing.
#include "commands.hpp"

namespace rtls::cli {
void register_twr(CLI::App&) {}
}  // namespace rtls::cli
