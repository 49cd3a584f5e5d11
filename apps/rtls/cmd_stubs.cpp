// Temporary until io / quality land.
#include "commands.hpp"
namespace rtls::cli {
void register_solve(CLI::App&) {}
void register_eval(CLI::App&) {}
void register_crlb(CLI::App&) {}
}  // namespace rtls::cli
