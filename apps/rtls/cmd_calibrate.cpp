// `rtls calibrate` — placeholder until its issue lands; it registers nothing.
#include "commands.hpp"

namespace rtls::cli {
void register_calibrate(CLI::App&) {}
}  // namespace rtls::cli
