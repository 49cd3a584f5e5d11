// `rtls track` — placeholder until its issue lands; it registers nothing.
#include "commands.hpp"

namespace rtls::cli {
void register_track(CLI::App&) {}
}  // namespace rtls::cli
